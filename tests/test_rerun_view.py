"""`bearing-twin view` / bearing_twin.viz.record_bag: a bag into a rerun recording, read back.

The .rrd is read with rerun.chunk.RrdReader (bearing_twin.viz.readback) and compared with the bag it
came from: entity paths, samples per series, sample times and values, spectra, fault markers, verdicts.
"""
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('rclpy')

from bearing_twin.bags.reader import deserialize, open_bag  # noqa: E402
from bearing_twin.bags.twin_bag import write_twin_bag  # noqa: E402
from bearing_twin.bags.writer import BagWriter  # noqa: E402
from bearing_twin.cli.main import main  # noqa: E402
from bearing_twin.model.bearing_geometry import bearing_by_designation, fault_frequencies  # noqa: E402
from bearing_twin.model.config import load_config  # noqa: E402
from bearing_twin.model.twin import Twin  # noqa: E402
from bearing_twin.wire.messages import pointcloud_arrays, spectrum_message  # noqa: E402
from bearing_twin.viz import entities as E  # noqa: E402
from bearing_twin.viz import record_bag  # noqa: E402
from bearing_twin.viz.readback import blueprint_layout, covered, read_rrd, scalars, tensor_values  # noqa: E402

SHARED = Path(__file__).resolve().parents[1].parent / 'shared'
BAG_S = 2.0
HOP_S = 0.5


@pytest.fixture(scope='module')
def faulty_bag(tmp_path_factory):
    p = tmp_path_factory.mktemp('faulty') / 'outer.mcap'
    write_twin_bag(Twin(load_config(scenario='default')), BAG_S, p)   # 1 mm outer-race spall
    return p


@pytest.fixture(scope='module')
def faulty_rrd(faulty_bag):
    # not the bag's default FILE.rrd, which the bad-input tests below may leave half written
    rrd = faulty_bag.with_name('outer_view.rrd')
    summary = record_bag(faulty_bag, rrd)
    return summary, read_rrd(rrd)


def bag_clouds(path, topic):
    bag = open_bag(path)
    return [pointcloud_arrays(deserialize(bag, m)) for m in bag.messages([topic])]


def test_entity_paths_and_samples_per_series_match_the_bag(faulty_bag, faulty_rrd):
    summary, rrd = faulty_rrd
    assert {E.ACCEL.path, E.DISP.path, E.CURRENT.path, E.SPECTRUM, E.VERDICTS, E.CONFIDENCE} <= set(rrd)
    assert {s.decimated_path for s in E.ALL_SERIES if s.decimated_hz} <= set(rrd)
    # speed and torques: decimated only; motor/signals carries the speed sample by sample
    assert not {E.SPEED.path, E.TORQUE.path, E.LOAD.path, E.FRICTION.path, E.SPEED_MEAN.path} & set(rrd)
    assert set(E.MARKER_PATHS) <= set(rrd)
    vib = bag_clouds(faulty_bag, '/bearing/vibration')
    sig = bag_clouds(faulty_bag, '/motor/signals')
    n_vib = sum(c['t_offset'].size for _, c in vib)
    n_sig = sum(c['t_offset'].size for _, c in sig)
    assert n_vib == int(BAG_S * 50000) and n_sig == int(BAG_S * 5000)
    # a 2 s bag lies inside the recent window: every sample at the full rate too
    for path, n in ((E.ACCEL.path, n_vib), (E.DISP.path, n_vib), (E.CURRENT.path, n_sig)):
        assert rrd[path].rows == n == summary['rows'][path], path
    # every sample at its own time: header.stamp + t_offset, 20 us apart, and the bag's values
    t = rrd[E.ACCEL.path].time_ns()
    expect_t = np.concatenate([s + np.round(c['t_offset'] * 1e9).astype(np.int64) for s, c in vib])
    np.testing.assert_array_equal(t, expect_t)
    assert set(np.diff(t)) == {20_000}
    a = scalars(rrd[E.ACCEL.path])
    np.testing.assert_array_equal(a[:, 0], np.concatenate([c['accel_x'] for _, c in vib]))
    np.testing.assert_array_equal(a[:, 1], np.concatenate([c['accel_y'] for _, c in vib]))
    # displacement in um, as its plot is named
    np.testing.assert_array_equal(scalars(rrd[E.DISP.path])[:, 1],
                                  np.concatenate([c['disp_y'] for _, c in vib]).astype(np.float64) * 1e6)
    cur = scalars(rrd[E.CURRENT.path])
    assert cur.shape == (n_sig, 3)
    np.testing.assert_array_equal(cur[:, 2], np.concatenate([c['current_c'] for _, c in sig]))
    # the twin's timeline runs from the bag's first stamp to its last sample
    assert t[0] == vib[0][0] and t[-1] == pytest.approx(BAG_S * 1e9 - 20_000)


def test_outer_race_bag_shows_bpfo_in_spectrum_markers_and_verdicts(faulty_rrd):
    summary, rrd = faulty_rrd
    assert summary['verdicts_from'] == 'analysis of the bag'
    n = int(BAG_S / HOP_S)                        # one analysis per hop of data time, as the node
    assert rrd[E.VERDICTS].rows == n and rrd[E.SPECTRUM].rows == n
    texts = rrd[E.VERDICTS].values('TextLog:text')
    levels = [v[0] for v in rrd[E.VERDICTS].values('TextLog:level')]
    assert levels == ['ERROR'] * n, texts            # a fault verdict is an ERROR-level line
    assert all(t[0].startswith('outer_race fault, confidence 0.') and t[0].endswith(' rpm') for t in texts)
    geom = bearing_by_designation('6203_paper')
    speed = scalars(rrd[E.SPEED.decimated_path])[:, 0].mean() / (2 * np.pi)
    bpfo = fault_frequencies(geom, speed)['bpfo']
    marks = tensor_values(rrd[E.marker_path('bpfo')].values('BarChart:abscissa')[-1])
    np.testing.assert_allclose(marks, [bpfo, 2 * bpfo, 3 * bpfo], rtol=2e-3)
    ftf = tensor_values(rrd[E.marker_path('ftf')].values('BarChart:abscissa')[-1])
    assert ftf[0] == pytest.approx(fault_frequencies(geom, speed)['ftf'], rel=2e-3)
    # the physics: every spectrum has its line where the BPFO marker stands, well above the floor and
    # above the BPFI and 2xBSF lines (measured here: 8-11x the median, 3.7-9x the others)
    for fv, av in zip(rrd[E.SPECTRUM].values('BarChart:abscissa'), rrd[E.SPECTRUM].values('BarChart:values')):
        f, amp = tensor_values(fv), tensor_values(av)
        assert f[0] > 0                                 # the DC bin is left out

        def line(hz, f=f, amp=amp):
            return amp[np.abs(f - hz) <= 0.02 * hz].max()
        ff = fault_frequencies(geom, speed)
        assert line(bpfo) > 5 * np.median(amp)
        assert line(bpfo) > 2.5 * max(line(ff['bpfi']), line(2 * ff['bsf']))


def test_healthy_bag_gives_info_level_verdicts(tmp_path):
    bag = tmp_path / 'healthy.mcap'
    write_twin_bag(Twin(load_config(scenario='healthy')), 1.5, bag)
    rrd = tmp_path / 'healthy.rrd'
    record_bag(bag, rrd)
    log = read_rrd(rrd)[E.VERDICTS]
    levels = [v[0] for v in log.values('TextLog:level')]
    texts = [v[0] for v in log.values('TextLog:text')]
    assert levels and set(levels) == {'INFO'}, texts
    assert all(t.startswith('healthy') for t in texts)


def test_same_bag_gives_the_same_recording(faulty_bag, faulty_rrd, tmp_path):
    _, first = faulty_rrd
    again = tmp_path / 'again.rrd'
    record_bag(faulty_bag, again)
    second = read_rrd(again)
    assert {k: e.rows for k, e in first.items()} == {k: e.rows for k, e in second.items()}
    np.testing.assert_array_equal(scalars(first[E.DISP.path]), scalars(second[E.DISP.path]))
    assert first[E.VERDICTS].values('TextLog:text') == second[E.VERDICTS].values('TextLog:text')


def test_bag_with_recorded_verdicts_is_shown_as_recorded(tmp_path):
    """A bag recorded with an analysis node running: its verdicts and spectra, no second analysis."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message
    from bearing_twin.wire.messages import chunk_messages
    twin = Twin(load_config(scenario='healthy'))
    bag = tmp_path / 'recorded.mcap'
    values = {'verdict': 'unclear', 'confidence': '0.4', 'shaft_hz': '25', 'bearing': '6205',
              'window_end_ns': '200000000'}
    verdict = DiagnosticStatus(level=DiagnosticStatus.WARN, name='/bearing',
                               message='unclear (confidence 0.40)',
                               values=[KeyValue(key=k, value=v) for k, v in values.items()])
    other = DiagnosticStatus(level=DiagnosticStatus.ERROR, name='/other_motor/bearing', message='not ours')
    bridge = DiagnosticStatus(level=DiagnosticStatus.OK, name='/rerun_bridge', message='following')
    twin_ok = DiagnosticStatus(level=DiagnosticStatus.OK, name='/twin', message='running')
    twin_late = DiagnosticStatus(level=DiagnosticStatus.WARN, name='/twin', message='late ticks')
    with BagWriter(bag) as w:
        for topic, typ in (('/bearing/vibration', 'sensor_msgs/msg/PointCloud2'),
                           ('/motor/speed', 'geometry_msgs/msg/TwistStamped'),
                           ('/bearing/envelope_spectrum', 'sensor_msgs/msg/PointCloud2'),
                           ('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray')):
            w.add_topic(topic, typ, [{}])
        for k in range(10):
            stamp = k * 20_000_000
            for key, msg in chunk_messages(twin.advance(1000), stamp):
                if key in ('vibration', 'speed'):
                    topic = {'vibration': 'bearing/vibration', 'speed': 'motor/speed'}[key]
                    w.write_message('/' + topic, msg, stamp + 20_000_000)
        diag = DiagnosticArray(status=[verdict, other, bridge, twin_ok, twin_late])
        diag.header.stamp.nanosec = 200_000_000
        # rclpy's own CDR: the bags' mcap_ros2 encoder takes the level as an int, rclpy holds bytes
        w.write('/diagnostics', serialize_message(diag), 200_000_001)
        freq = np.arange(0, 400, 0.5)
        w.write_message('/bearing/envelope_spectrum', spectrum_message(200_000_000, freq, np.ones_like(freq)),
                        200_000_002)
    rrd = tmp_path / 'recorded.rrd'
    summary = record_bag(bag, rrd)
    assert summary['verdicts_from'] == 'the bag' and summary['bearing'] == '6205'
    d = read_rrd(rrd)
    assert d[E.VERDICTS].rows == 1
    assert d[E.VERDICTS].values('TextLog:level') == [['WARN']]
    assert d[E.VERDICTS].values('TextLog:text') == [['unclear, confidence 0.40, 1500 rpm']]
    assert d[E.HEALTH].values('TextLog:text') == [['twin WARN: late ticks']]   # OK health is not logged
    assert d[E.HEALTH].values('TextLog:level') == [['WARN']]
    assert d[E.SPECTRUM].rows == 1
    bpfo = fault_frequencies(bearing_by_designation('6205'), 25.0)['bpfo']   # the verdict's bearing and speed
    assert tensor_values(d[E.marker_path('bpfo')].values('BarChart:abscissa')[0])[0] == pytest.approx(bpfo)


def test_imported_cwru_recording_views_like_a_twin_bag(tmp_path):
    src = SHARED / 'data' / 'cwru' / 'OR007@6_0.mat'
    if not src.exists():
        pytest.skip(f'{src} is absent (../shared beside the repository holds the CWRU data)')
    from bearing_twin.bags.importer import import_to_bag
    from bearing_twin.viz.rates import fir_taps
    bag = tmp_path / 'cwru.mcap'
    info = import_to_bag(src, bag)
    rrd = tmp_path / 'cwru.rrd'
    assert main(['view', str(bag), '--rrd', str(rrd)]) == 0
    d = read_rrd(rrd)
    # 12 kHz: decimated by 2 for the whole run, the full rate in the bursts and the last 2 s
    assert d[E.ACCEL.decimated_path].rows == pytest.approx(info['samples'] / 2, abs=fir_taps(2).size)
    assert 2.5 * 12000 <= d[E.ACCEL.path].rows < info['samples'] and scalars(d[E.ACCEL.path]).shape[1] == 1
    assert E.DISP.path not in d and E.SPEED.decimated_path not in d   # an accelerometer channel, nothing else
    assert d[E.SPEED_MEAN.path].rows == len(list(open_bag(bag).messages(['/motor/speed'])))
    texts = [v[0] for v in d[E.VERDICTS].values('TextLog:text')]
    assert texts
    assert sum(t.startswith('outer_race fault') for t in texts) >= 0.8 * len(texts), texts
    assert d[E.SPECTRUM].rows == len(texts)


def test_bag_without_speed_is_analysed_at_the_given_rpm(tmp_path, capsys):
    from bearing_twin.wire.messages import chunk_messages
    twin = Twin(load_config(scenario='default'))
    bag = tmp_path / 'accel_only.mcap'
    with BagWriter(bag) as w:
        w.add_topic('/bearing/vibration', 'sensor_msgs/msg/PointCloud2', [{}])
        for k in range(60):
            msg = dict(chunk_messages(twin.advance(1000), k * 20_000_000))['vibration']
            w.write_message('/bearing/vibration', msg, (k + 1) * 20_000_000)
    assert main(['view', str(bag), '--rrd', str(tmp_path / 'a.rrd')]) == 0
    assert 'note: no motor/speed in the bag: no analysis (give --rpm)' in capsys.readouterr().out
    assert E.VERDICTS not in read_rrd(tmp_path / 'a.rrd')
    assert main(['view', str(bag), '--rrd', str(tmp_path / 'b.rrd'), '--rpm', '1500']) == 0
    texts = read_rrd(tmp_path / 'b.rrd')[E.VERDICTS].values('TextLog:text')
    assert len(texts) == 2 and all(t[0].startswith('outer_race fault') and '1500 rpm' in t[0] for t in texts)


@pytest.mark.parametrize('argv, message', [
    (['view', '{tmp}/missing.mcap'], 'no such file'),
    (['view', '{tmp}/notes.txt'], 'expected an .mcap bag'),
    (['view', '{bag}', '--rrd', '{tmp}/out.png'], 'must end in .rrd'),
    (['view', '{bag}', '--rrd', '{tmp}/no/dir/out.rrd'], 'does not exist'),
    (['view', '{bag}', '--bearing', 'nonsense'], "unknown bearings parameter set 'nonsense'"),
    (['view', '{bag}', '--channel', 'accel_z'], "no vibration field 'accel_z'"),
    (['view', '{bag}', '--spawn'], 'needs a desktop'),
    (['view', '{bag}', '--rpm', '-5'], 'must be a positive shaft speed'),
])
def test_bad_input_gives_one_error_line(argv, message, faulty_bag, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv('DISPLAY', raising=False)
    monkeypatch.delenv('WAYLAND_DISPLAY', raising=False)
    (tmp_path / 'notes.txt').write_text('not a bag')
    argv = [a.format(tmp=tmp_path, bag=faulty_bag) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('bearing-twin view: error:') and message in err[0], err
    assert not (tmp_path / 'out.rrd').exists()


def test_blueprint_puts_series_on_top_spectrum_below_and_verdicts_beside(faulty_bag, faulty_rrd):
    _, rrd = faulty_rrd
    bp = blueprint_layout(faulty_bag.with_name('outer_view.rrd'))
    views, boxes = bp['views'], bp['containers']
    root = boxes[bp['root']]
    assert root['kind'] == 'horizontal' and len(root['contents']) == 2
    left, right = (boxes.get(c) for c in root['contents'])
    assert left['kind'] == 'vertical' and right['kind'] == 'vertical'
    top, below = left['contents']

    def views_under(node):
        if node in views:
            return [views[node]]
        return [v for c in boxes[node]['contents'] for v in views_under(c)]
    assert {v['class'] for v in views_under(top)} == {'TimeSeries'}
    assert views[below]['class'] == 'BarChart'
    assert 'TextLog' in {v['class'] for v in views_under(root['contents'][1])}
    # every entity the recording holds is on the screen, in a view of the right kind
    kind = {E.SPECTRUM: 'BarChart', E.VERDICTS: 'TextLog'}
    for path in rrd:
        shown = [v['class'] for v in views.values() if covered(path, v.get('contents', []))]
        assert shown, f'{path} is in no view'
        if path in kind:
            assert shown == [kind[path]]


def test_verdict_panel_shows_the_whole_line_without_entity_paths(faulty_bag, faulty_rrd):
    """A third of the width, level and line (no time, no entity path); every verdict line fits it."""
    from bearing_twin.viz.blueprint import VERDICT_LINE_CHARS
    _, rrd = faulty_rrd
    bp = blueprint_layout(faulty_bag.with_name('outer_view.rrd'))
    views, boxes = bp['views'], bp['containers']
    root = boxes[bp['root']]
    assert root['shares'] == [2.0, 1.0]               # signals and spectrum | verdicts
    right = boxes[root['contents'][1]]
    log_id = right['contents'][0]
    log = views[log_id]
    assert log['class'] == 'TextLog' and log['name'] == 'verdicts'
    assert log['properties']['TextLogColumns'] == {'timeline_columns': [],
                                                   'text_log_columns': ['loglevel', 'body']}
    assert right['shares'][0] >= 3 * right['shares'][1]   # the log over the confidence trace
    texts = [t[0] for t in rrd[E.VERDICTS].values('TextLog:text')]
    assert texts and max(map(len, texts)) <= VERDICT_LINE_CHARS, texts


def test_plots_name_their_units_and_legends_name_series_not_paths(faulty_bag, faulty_rrd):
    from bearing_twin.viz.readback import series_names
    _, rrd = faulty_rrd
    path = faulty_bag.with_name('outer_view.rrd')
    views = blueprint_layout(path)['views'].values()
    names = {v['name'] for v in views}
    assert {'outer-ring acceleration (m/s²)', 'outer-ring displacement (µm)', 'shaft speed (rad/s)',
            'motor torque (N m)', 'load (N m)', 'bearing friction (mN m)', 'phase currents (A)',
            'verdict confidence (0 to 1)'} <= names, names
    spectrum = next(v for v in views if v['class'] == 'BarChart')
    assert spectrum['name'].startswith(f'envelope spectrum ({E.SPECTRUM_UNIT})')
    # the bar chart's legend shows entity paths: its entities are single names at the root
    assert spectrum['contents'] == [E.SPECTRUM, 'BPFO', 'BPFI', '2xBSF', 'FTF']
    # each torque on its own axis: no view holds two of them
    for v in views:
        assert len({E.TORQUE.decimated_path, E.LOAD.decimated_path, E.FRICTION.decimated_path}
                   & set(v['contents'])) <= 1
    legends = series_names(path)
    assert legends[E.ACCEL.path] == ['x', 'y'] and legends[E.ACCEL.decimated_path] == ['x, 5 kHz', 'y, 5 kHz']
    assert legends[E.DISP.decimated_path] == ['x, 2.5 kHz', 'y, 2.5 kHz']
    assert legends[E.FRICTION.decimated_path] == ['bearing friction, 500 Hz']
    # friction in mN m: about 0.5 mN m for the twin's bearing; the spectrum over its median: floor 1
    friction = scalars(rrd[E.FRICTION.decimated_path])[:, 0]
    assert 0.05 < np.median(friction) < 5
    amp = tensor_values(rrd[E.SPECTRUM].values('BarChart:values')[-1])
    assert np.median(amp) == pytest.approx(1.0)


def test_decimated_and_full_rate_series_agree(tmp_path):
    """Full rate in bursts and the recent window, the whole run decimated; where both exist, the
    decimated samples are the stated FIR filter of the full-rate ones at the same times."""
    from bearing_twin.viz.rates import Rates, fir_taps
    bag = tmp_path / 'long.mcap'
    write_twin_bag(Twin(load_config(scenario='default')), 3.0, bag)
    rates = Rates(period_s=1.0, burst_s=0.25, recent_s=0.5)
    rrd_path = tmp_path / 'long.rrd'
    summary = record_bag(bag, rrd_path, rates=rates)
    rrd = read_rrd(rrd_path)
    vib = bag_clouds(bag, '/bearing/vibration')
    t_all = np.concatenate([s + np.round(c['t_offset'] * 1e9).astype(np.int64) for s, c in vib])
    y_all = np.concatenate([c['accel_y'] for _, c in vib])
    rel = (t_all - t_all[0]) * 1e-9
    # the full-rate rows: exactly the samples in a burst or in the last 0.5 s
    expect = ((t_all - t_all[0]) % 1_000_000_000 < 250_000_000) | (t_all >= t_all[-1] - 500_000_000)
    full = rrd[E.ACCEL.path]
    np.testing.assert_array_equal(full.time_ns(), t_all[expect])
    assert summary['rows'][E.ACCEL.path] == expect.sum() < 0.5 * t_all.size
    # a Clear after each burst but the last, so that no line joins one burst to the next
    assert sorted(full.clears) == [int(t_all[np.flatnonzero((rel >= k) & (rel < k + 0.25))[-1]]) + 1
                                   for k in (0, 1, 2)]
    # the decimated series: the whole run at 5 kHz, from the first full filter window to the last
    dec = rrd[E.ACCEL.decimated_path]
    td = dec.time_ns()
    h = fir_taps(10)
    c = (h.size - 1) // 2
    assert set(np.diff(td)) == {200_000}
    assert td[0] - t_all[0] <= (c + 10) * 20_000 and t_all[-1] - td[-1] <= (c + 10) * 20_000
    assert summary['rates_hz'][E.ACCEL.decimated_path] == pytest.approx(5000.0)
    idx = np.searchsorted(t_all, td)
    np.testing.assert_array_equal(t_all[idx], td)         # decimated samples sit on input samples
    want = np.array([h @ y_all[i - c:i + c + 1] for i in idx])
    np.testing.assert_allclose(scalars(dec)[:, 1], want, rtol=0, atol=1e-9 * np.abs(y_all).max())
    # and in the recent window the decimated trace follows the full-rate one (the signal lies mostly
    # below the 2 kHz pass band: 97 % of its power)
    recent = td > t_all[-1] - 0.5e9 + c * 20_000
    on_full = np.interp(td[recent], full.time_ns(), scalars(full)[:, 1])
    err = scalars(dec)[recent, 1] - on_full
    assert np.sqrt(np.mean(err ** 2)) < 0.3 * np.sqrt(np.mean(on_full ** 2))
