"""Sample plausibility before the detector: each check, the clean part, and what analyze then says."""
import json

import numpy as np
import pytest

import corruption as C
from bag_helpers import CWRU, REPO, cli, need_shared
from bearing_twin.analysis import plausibility as P
from bearing_twin.analysis.screening import diagnose_screened
from bearing_twin.model.bearing_geometry import bearing_by_designation

FS = 20000.0
BAG = REPO / 'bags' / 'outer_race_1mm_1500rpm.mcap'


def noise(n=40000, seed=0):
    return np.random.default_rng(seed).standard_normal(n)


@pytest.mark.parametrize('check, spoil', [
    ('non_finite', lambda x: x.__setitem__(slice(100, 103), np.nan)),
    ('beyond_bound', lambda x: x.__setitem__(5000, 1.6e37)),
    ('stuck', lambda x: x.__setitem__(slice(9000, 9000 + P.STUCK_RUN), 0.25)),
    ('clipped', lambda x: x.__setitem__(slice(20000, 20000 + P.CLIP_RUN), x.max() + 1)),
])
def test_each_check_names_itself_and_the_clean_part_avoids_it(check, spoil):
    x = noise()
    assert P.assess(x, FS).ok and P.check_block(x) is None
    spoil(x)
    p = P.assess(x, FS)
    assert [e['check'] for e in p.excluded] == [check]
    assert P.check_block(x)[0] == check
    clean = x[p.clean]
    assert P.assess(clean, FS).ok and clean.size > x.size / 3
    assert check in p.describe() and not p.mostly_implausible


def test_shorter_runs_and_single_peaks_are_not_flagged():
    x = noise()
    x[100:100 + P.STUCK_RUN - 1] = 0.5          # one sample short of stuck
    x[3000] = x.max() + 5                      # a single-sample peak is a real impulse
    x[7000:7000 + P.CLIP_RUN - 1] = x.max()    # and 3 at the peak: not yet a flat top
    assert P.assess(x, FS).ok


def test_time_base_breaks_split_the_record():
    t = np.arange(40000) / FS
    t[25000:] += 0.01                          # a dropped message of 10 ms
    breaks = P.time_base_breaks(t, FS)
    assert breaks == [[25000, pytest.approx(0.01 + 1 / FS)]]
    p = P.assess(noise(), FS, breaks=breaks)
    assert p.clean == slice(0, 25000) and p.excluded[0]['check'] == 'time_base'
    assert P.check_block(noise(100), t[24950:25050] - t[24950], FS)[0] == 'time_base'


def test_speed_check():
    assert P.check_speed(157.0) is None
    assert P.check_speed(float('nan'))[0] == 'speed' and P.check_speed(2e4)[0] == 'speed'
    s = np.full(40000, 157.0)
    s[:30000] = np.inf
    p = P.assess(noise(), FS, speed=s)
    assert p.mostly_implausible and p.clean == slice(30000, 40000)


def test_real_and_shipped_records_are_plausible():
    """The bounds do not flag what real sensors and the twin give (figures in the module's docstring)."""
    from bearing_twin.io.recordings import load_signal
    for bag in sorted((REPO / 'bags').glob('*.mcap')):
        rec = load_signal(bag)
        assert P.assess(rec.signal, rec.fs_hz, rec.source['time_base_breaks'], rec.speed_rad_s).ok, bag
    need_shared(CWRU)
    files = sorted(CWRU.parent.glob('cwru*/*.mat'))
    for f in files:
        rec = load_signal(f, fs=12000.0, rpm=1797)
        p = P.assess(rec.signal, rec.fs_hz)
        assert p.ok, (f.name, p.describe())
    assert len(files) >= 30


def test_mostly_implausible_record_is_unclear_never_healthy():
    geom = bearing_by_designation('6205')
    x = noise(48000) * 0.1
    x[:30000] = 0.0                             # a dead channel for most of the record
    d, p = diagnose_screened(x, 12000.0, 29.95, geom)
    assert p.mostly_implausible and d.verdict == 'unclear' and d.confidence == 0.0
    assert d.details['plausibility']['excluded'][0]['check'] == 'stuck'
    d, p = diagnose_screened(x[:32000], 12000.0, 29.95, geom)  # clean part too short to diagnose
    assert d is None and not p.ok


def _bag(tmp_path, edit):
    return C.rewrite_bag(BAG, tmp_path / 'edited.mcap', edit)


def test_analyze_bag_with_a_huge_sample_uses_the_clean_part(tmp_path):
    def edit(k, cols):
        if k == 30:
            cols['accel_y'][100] = 1.6e37
    rc, out, err = cli('analyze', _bag(tmp_path, edit), '--json')
    assert rc == 0, err
    res = json.loads(out)
    assert res['plausibility']['excluded'] == [{'check': 'beyond_bound', 'samples': 1, 'first_s': 0.602,
                                                'last_s': 0.602}]
    assert res['details']['plausibility']['clean_s'][0] > 0.6
    assert res['verdict'] == 'outer_race'     # the clean 0.9 s still show the fault


def test_analyze_bag_mostly_stuck_is_unclear(tmp_path):
    def edit(k, cols):
        if k < 45:
            cols['accel_y'][:] = 0.0
    path = _bag(tmp_path, edit)
    rc, out, err = cli('analyze', path, '--json')
    assert rc == 0, err
    res = json.loads(out)
    assert res['verdict'] == 'unclear' and res['confidence'] == 0.0
    plaus = res['plausibility']
    assert plaus['mostly_implausible'] and plaus['excluded'][0]['check'] == 'stuck'
    rc, out, err = cli('analyze', path)
    assert rc == 0 and 'implausible samples: excluded stuck' in out and 'verdict: unclear' in out


def test_compare_refuses_an_implausible_recording(tmp_path):
    def edit(k, cols):
        if k == 10:
            cols['accel_y'][:] = 6.0e34
    rc, out, err = cli('compare', _bag(tmp_path, edit), '--twin', 'default', '--json')
    assert rc == 2 and 'implausible recorded samples' in err and len(err.strip().splitlines()) == 1


def test_view_analysis_gives_a_warn_and_no_verdict_for_an_implausible_block():
    from bearing_twin.viz.bag_analysis import analyse_blocks
    from bearing_twin.viz.verdicts import WARN
    fs, n = C.FS, 1200
    x = C.signal(40 * n) * 9.80665
    blocks, speeds = [], []
    for k in range(40):
        stamp = round(k * n * 1e9 / fs)
        b = x[k * n:(k + 1) * n].copy()
        if k == 15:
            b[10:20] = np.nan
        blocks.append((stamp, fs, b, np.arange(n) / fs))
        speeds.append((stamp, 2 * np.pi * C.RPM / 60))
    speeds.append((speeds[-1][0], float('inf')))
    res = analyse_blocks(blocks, speeds, bearing_by_designation('6205'), '6205')
    warns = [r for r in res if r.status.values.get('plausibility_check')]
    assert [r.status.values['plausibility_check'] for r in warns] == ['non_finite', 'speed']
    assert all(r.status.level == WARN and 'verdict' not in r.status.values for r in warns)
    bad_lo, bad_hi = blocks[15][0], blocks[16][0]
    verdicts = [r for r in res if 'verdict' in r.status.values]
    assert len(verdicts) >= 3
    for r in verdicts:
        lo, hi = int(r.status.values['window_start_ns']), int(r.status.values['window_end_ns'])
        assert hi <= bad_lo or lo >= bad_hi
