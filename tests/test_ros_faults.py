"""twin_node + analysis_node over real DDS: run-time faults are flagged with the right location.

A healthy real-time run of 20 s raises no fault flag; a spall set with `ros2 param set`-style requests is
flagged within 5 s with its location, and removing it returns the status to OK.
"""
import time

import pytest

from ros_helpers import ERROR, OK, RosWorld, analysis_spec, diag_values, statuses, twin_spec

pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.fixture(scope='module')
def world(tmp_path_factory):
    w = RosWorld(tmp_path_factory.mktemp('faults'))
    w.diag = w.collect('diagnostics')
    w.spectra = w.collect('envelope_spectrum')
    w.nodes = w.start(twin_spec(scenario='healthy'), analysis_spec(), name='stack')
    w.wait(lambda: verdicts(w), 60.0, 'the first verdict')
    yield w
    rcs = w.stop(w.nodes)
    w.close()
    assert rcs == [0, 0], f'exit codes {rcs}\n{w.log_text(w.nodes)}'


def verdicts(w, after=0):
    return [(s.level, diag_values(s)) for s in statuses(w.diag, '/bearing')[after:]
            if any(kv.key == 'verdict' for kv in s.values)]


@pytest.mark.timeout(300)     # 20 s here under load; the 120 s default would cut it on a busier machine
def test_healthy_run_of_20_s_raises_no_fault_flag(world):
    w = world
    start = verdicts(w)[0][1]['window_end_ns']
    w.wait(lambda: int(verdicts(w)[-1][1]['window_end_ns']) - int(start) >= 20e9, 60.0, '20 s of verdicts')
    got = verdicts(w)
    assert len(got) >= 38                      # one per 0.5 s hop
    flags = [(lvl, v['verdict']) for lvl, v in got if lvl != OK or v['verdict'] != 'healthy']
    assert not flags, flags
    last = got[-1][1]
    for key in ('confidence', 'bpfo_hz', 'bpfi_hz', 'bsf_hz', 'ftf_hz', 'velocity_rms_mm_s', 'iso_zone',
                'shaft_hz', 'analysis_time_ms'):
        assert key in last, key
    from bearing_twin.model.bearing_geometry import bearing_by_designation, fault_frequencies
    expected = fault_frequencies(bearing_by_designation('6203_paper'), float(last['shaft_hz']))
    assert float(last['bpfo_hz']) == pytest.approx(expected['bpfo'], rel=1e-4)
    assert 24.5 < float(last['shaft_hz']) < 25.0          # 1500 rpm set-point, no-load slip
    assert w.spectra, 'an envelope spectrum is published with each verdict'


@pytest.mark.parametrize('fault, location', [
    ('outer_race parabolic length_mm=1.0 angle_deg=270', 'outer_race'),
    ('inner_race rectangular length_mm=1.0 angle_deg=0', 'inner_race'),
])
def test_fault_set_at_run_time_is_flagged_within_5_s_and_removal_returns_to_ok(world, fault, location):
    w = world
    n = len(statuses(w.diag, '/bearing'))
    (res,) = w.set_parameters('/twin_node', faults=[fault])
    t_set = time.monotonic()
    assert res.successful, res.reason
    w.wait(lambda: any(v['verdict'] == location and lvl == ERROR for lvl, v in verdicts(w, n)), 5.0,
           f'an ERROR {location} verdict')
    delay = time.monotonic() - t_set
    wrong = [v['verdict'] for _, v in verdicts(w, n) if v['verdict'] not in (location, 'healthy', 'unclear')]
    assert not wrong, wrong
    assert delay <= 5.0
    n = len(statuses(w.diag, '/bearing'))
    (res,) = w.set_parameters('/twin_node', faults=[])
    assert res.successful, res.reason
    w.wait(lambda: any(lvl == OK and v['verdict'] == 'healthy' for lvl, v in verdicts(w, n)), 5.0,
           'the status back at OK')
