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
    rrd = faulty_bag.with_suffix('.rrd')
    summary = record_bag(faulty_bag, rrd)
    return summary, read_rrd(rrd)


def bag_clouds(path, topic):
    bag = open_bag(path)
    return [pointcloud_arrays(deserialize(bag, m)) for m in bag.messages([topic])]


def test_entity_paths_and_samples_per_series_match_the_bag(faulty_bag, faulty_rrd):
    summary, rrd = faulty_rrd
    assert {E.ACCEL.path, E.DISP.path, E.SPEED.path, E.TORQUE.path, E.CURRENT.path,
            E.SPECTRUM, E.VERDICTS, E.CONFIDENCE} <= set(rrd)
    assert E.SPEED_MEAN.path not in rrd      # motor/signals carries the speed sample by sample
    assert {E.marker_path(f) for f in E.MARKER_FAMILIES} <= set(rrd)
    vib = bag_clouds(faulty_bag, '/bearing/vibration')
    sig = bag_clouds(faulty_bag, '/motor/signals')
    n_vib = sum(c['t_offset'].size for _, c in vib)
    n_sig = sum(c['t_offset'].size for _, c in sig)
    assert n_vib == int(BAG_S * 50000) and n_sig == int(BAG_S * 5000)
    for path, n in ((E.ACCEL.path, n_vib), (E.DISP.path, n_vib), (E.SPEED.path, n_sig),
                    (E.TORQUE.path, n_sig), (E.CURRENT.path, n_sig)):
        assert rrd[path].rows == n == summary['rows'][path], path
    # every sample at its own time: header.stamp + t_offset, 20 us apart, and the bag's values
    t = rrd[E.ACCEL.path].time_ns()
    expect_t = np.concatenate([s + np.round(c['t_offset'] * 1e9).astype(np.int64) for s, c in vib])
    np.testing.assert_array_equal(t, expect_t)
    assert set(np.diff(t)) == {20_000}
    a = scalars(rrd[E.ACCEL.path])
    np.testing.assert_array_equal(a[:, 0], np.concatenate([c['accel_x'] for _, c in vib]))
    np.testing.assert_array_equal(a[:, 1], np.concatenate([c['accel_y'] for _, c in vib]))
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
    assert all(t[0].startswith('outer_race fault') and 'BPFO' in t[0] for t in texts)
    geom = bearing_by_designation('6203_paper')
    speed = scalars(rrd[E.SPEED.path])[:, 0].mean() / (2 * np.pi)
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
    assert d[E.VERDICTS].values('TextLog:text')[0][0].startswith('unclear (confidence 0.40); shaft 1500 rpm')
    assert d[E.HEALTH].values('TextLog:text') == [['WARN: late ticks']]   # OK health is not logged
    assert d[E.HEALTH].values('TextLog:level') == [['WARN']]
    assert d[E.SPECTRUM].rows == 1
    bpfo = fault_frequencies(bearing_by_designation('6205'), 25.0)['bpfo']   # the verdict's bearing and speed
    assert tensor_values(d[E.marker_path('bpfo')].values('BarChart:abscissa')[0])[0] == pytest.approx(bpfo)


def test_imported_cwru_recording_views_like_a_twin_bag(tmp_path):
    src = SHARED / 'data' / 'cwru' / 'OR007@6_0.mat'
    if not src.exists():
        pytest.skip(f'{src} is absent (../shared beside the repository holds the CWRU data)')
    from bearing_twin.bags.importer import import_to_bag
    bag = tmp_path / 'cwru.mcap'
    info = import_to_bag(src, bag)
    rrd = tmp_path / 'cwru.rrd'
    assert main(['view', str(bag), '--rrd', str(rrd)]) == 0
    d = read_rrd(rrd)
    assert d[E.ACCEL.path].rows == info['samples'] and scalars(d[E.ACCEL.path]).shape[1] == 1
    assert E.DISP.path not in d and E.SPEED.path not in d        # an accelerometer channel, nothing else
    assert d[E.SPEED_MEAN.path].rows == len(list(open_bag(bag).messages(['/motor/speed'])))
    texts = [v[0] for v in d[E.VERDICTS].values('TextLog:text')]
    assert texts and all('bearing 6205' in t for t in texts)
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
    bp = blueprint_layout(faulty_bag.with_suffix('.rrd'))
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
