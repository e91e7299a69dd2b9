"""A numerical failure of the model (NaN state) is an ERROR on /diagnostics, and the twin carries on."""
import pytest

from ros_helpers import ERROR, diag_values, statuses, twin_spec

pytestmark = [pytest.mark.ros, pytest.mark.slow]

# One bearing sub-step per 1 ms sample (50 times the default 20 us): the contact forces, an explicit input
# of the exponential integrator, make it diverge within every chunk, which is what a bad configuration
# does in the field. (With contacts much stiffer than Table 1's the twin already refuses to start: its
# static bearing state cannot be solved.)
UNSTABLE = ['simulation.sample_rate_hz=1000', 'simulation.bearing_substeps=1']


def test_nan_state_is_reported_as_error_and_the_twin_keeps_publishing(ros_world):
    w = ros_world
    diag = w.collect('diagnostics')
    vib = w.collect('vibration')
    speed = w.collect('speed')
    nodes = w.start(twin_spec(scenario='healthy', config_overrides=UNSTABLE), name='unstable')
    w.wait(lambda: any(s.level == ERROR for s in statuses(diag, '/twin')), 60.0, 'an ERROR status')
    err = next(s for s in statuses(diag, '/twin') if s.level == ERROR)
    assert 'non-finite model state' in err.message
    n = len(vib)
    # the stream goes on (what the model's recovered numbers are worth is the model's business)
    w.wait(lambda: len(vib) >= n + 50 and len(speed) >= 50, 20.0, 'chunks after the failure')
    last = diag_values(statuses(diag, '/twin')[-1])
    assert int(last['numerics_failures']) >= 1 and 'recovered' in last['numerics']
    assert nodes.exited() == []
    assert w.stop(nodes) == [0]
