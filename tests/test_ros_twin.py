"""twin_node over real DDS: commands, parameters, refusals, contiguous stamps.

One real-time twin process serves every test of this module (the checks run one after the other on
the same live node, which is how a monitoring stack sees it); the last test needs 30 s of its stream.
"""
import math

import pytest

from ros_helpers import RosWorld, WARN, diag_values, statuses, twin_spec

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FS_HZ = 50_000
CHUNK = 1000


@pytest.fixture(scope='module')
def world(tmp_path_factory):
    w = RosWorld(tmp_path_factory.mktemp('twin'))
    w.vibration = w.collect('vibration')
    w.speed = w.collect('speed')
    w.friction = w.collect('friction_torque')
    w.signals = w.collect('signals')
    w.diag = w.collect('diagnostics')
    w.cmd_speed = w.publisher('cmd_speed')
    w.cmd_load = w.publisher('cmd_load')
    w.nodes = w.start(twin_spec(scenario='healthy'), name='twin')
    w.wait(lambda: len(w.vibration) > 0 and len(w.speed) > 0, 60.0, 'the first chunk')
    w.wait_matched(w.cmd_speed)
    w.wait_matched(w.cmd_load)
    yield w
    rcs = w.stop(w.nodes)
    w.close()
    assert rcs == [0], f'twin_node exit codes {rcs}\n{w.log_text(w.nodes)}'


def twin_status(w):
    return [diag_values(s) for s in statuses(w.diag, '/twin')]


def settle(w, box, value_of, target, tol, hold_s=1.0, timeout_s=15.0):
    """Wait until value_of(msg) has stayed within tol of target for hold_s of chunks; returns the mean."""
    need = int(hold_s / 0.02)

    def settled():
        tail = box[-need:]
        return len(tail) == need and all(abs(value_of(m) - target) <= tol for m in tail)
    start = len(box)
    w.wait(lambda: len(box) - start >= need and settled(), timeout_s, f'settling at {target}')
    tail = box[-need:]
    return sum(value_of(m) for m in tail) / len(tail)


def publish_and_follow(w, pub, value):
    from std_msgs.msg import Float64
    pub.publish(Float64(data=float(value)))


def test_speed_follows_cmd_speed_within_2_percent(world):
    w = world
    publish_and_follow(w, w.cmd_speed, 110.0)
    mean = settle(w, w.speed, lambda m: m.twist.angular.z, 110.0, 0.02 * 110.0)
    assert abs(mean - 110.0) <= 0.02 * 110.0
    assert w.get_parameters('/twin_node', 'speed_setpoint_rad_s') == [pytest.approx(110.0)]
    # the same through the parameter, with an integer as `ros2 param set ... 170` sends it
    (res,) = w.set_parameters('/twin_node', speed_setpoint_rad_s=170)
    assert res.successful, res.reason
    mean = settle(w, w.speed, lambda m: m.twist.angular.z, 170.0, 0.02 * 170.0)
    assert abs(mean - 170.0) <= 0.02 * 170.0
    publish_and_follow(w, w.cmd_speed, 157.07963267948966)


def test_load_changes_slip_as_the_motor_model_says(world):
    """Steady slip under load equals the T-equivalent-circuit balance of the same motor parameters."""
    from bearing_twin.model.config import load_config
    from bearing_twin.model.motor import steady_speed
    w = world
    motor = load_config(scenario='healthy').motor
    setpoint = 157.07963267948966
    f_supply = motor.pole_pairs * setpoint / (2 * math.pi)
    w_sync = setpoint
    slips = {}
    for load in (0.5, 2.0):
        publish_and_follow(w, w.cmd_load, load)
        expected = steady_speed(motor, f_supply, load, extra_friction=0.0)
        # within 0.5 % of the expectation first, then compare the slip itself with the friction measured
        mean = settle(w, w.speed, lambda m: m.twist.angular.z, expected, 0.005 * expected)
        friction = sum(m.wrench.torque.z for m in w.friction[-50:]) / 50
        expected = steady_speed(motor, f_supply, load, extra_friction=friction)
        slip, slip_expected = (w_sync - mean) / w_sync, (w_sync - expected) / w_sync
        assert slip == pytest.approx(slip_expected, rel=0.03), (load, slip, slip_expected)
        slips[load] = slip
    assert slips[2.0] > 3 * slips[0.5]        # slip grows with load, nearly in proportion
    publish_and_follow(w, w.cmd_load, 0.0)
    assert w.get_parameters('/twin_node', 'load_torque_n_m') == [0.0]


def test_invalid_parameters_are_refused_with_reason_and_the_twin_keeps_publishing(world):
    w = world
    cases = [
        ({'faults': ['inner_race length_mm=9']}, 'shorter than the rolling element'),
        ({'faults': ['middle_race']}, 'neither a location'),
        ({'speed_setpoint_rad_s': -5.0}, 'speed_setpoint'),
        ({'load_torque_n_m': 'heavy'}, 'expected a number'),
        ({'speed_setpoint_rad_s': float('nan')}, 'finite'),
        ({'chunk_period_s': 0.1}, 'read-only'),
        ({'scenario': 'default'}, 'read-only'),
    ]
    for values, reason in cases:
        (res,) = w.set_parameters('/twin_node', **values)
        assert not res.successful and reason in res.reason, (values, res.reason)
    assert w.get_parameters('/twin_node', 'faults', 'speed_setpoint_rad_s') == [
        [], pytest.approx(157.07963267948966)]
    n = len(w.vibration)
    w.wait(lambda: len(w.vibration) >= n + 25, 10.0, 'chunks after the refusals')


def test_non_finite_commands_are_ignored_and_reported(world):
    w = world
    from std_msgs.msg import Float64
    before = int(twin_status(w)[-1]['ignored_commands'])
    w.cmd_speed.publish(Float64(data=float('nan')))
    w.cmd_load.publish(Float64(data=float('inf')))
    w.wait(lambda: int(twin_status(w)[-1]['ignored_commands']) >= before + 2, 10.0, 'the report')
    warned = [s for s in statuses(w.diag, '/twin') if s.level == WARN and 'non-finite' in s.message]
    assert warned, 'a WARN status naming the ignored command'
    assert w.get_parameters('/twin_node', 'speed_setpoint_rad_s', 'load_torque_n_m') == [
        pytest.approx(157.07963267948966), 0.0]
    n = len(w.vibration)
    w.wait(lambda: len(w.vibration) >= n + 10, 10.0, 'chunks after the NaN command')
    assert all(math.isfinite(m.twist.angular.z) for m in w.speed[-10:])


@pytest.mark.timeout(300)     # 24 s here under load; the 120 s default would cut it on a busier machine
def test_stamps_are_contiguous_over_30_s(world):
    """No dropped, repeated or shifted sample: each chunk starts where the previous one ended."""
    from bearing_twin.wire.messages import pointcloud_arrays, stamp_to_ns
    w = world
    w.wait(lambda: len(w.vibration) >= 30 * 50, 60.0, '30 s of vibration')
    stamps = [stamp_to_ns(m.header.stamp) for m in w.vibration]
    step = CHUNK * 1_000_000_000 // FS_HZ
    steps = [b - a for a, b in zip(stamps, stamps[1:])]
    # a repeated or shifted chunk is the twin's fault; a whole number of chunks missing is the
    # transport's, where this test's process stalls past the topic's 1 s history (depth 50)
    odd = sorted({s for s in steps if s <= 0 or s % step})
    assert not odd, f'chunk stamp steps {odd[:5]} (expected multiples of {step} ns)'
    missing = sum(s // step - 1 for s in steps)
    assert missing <= 0.1 * len(stamps), f'{missing} chunks missing of {len(stamps) + missing}'
    first, cols = pointcloud_arrays(w.vibration[-1])
    assert len(cols['accel_y']) == CHUNK
    assert cols['t_offset'][1] == pytest.approx(1.0 / FS_HZ) and cols['t_offset'][-1] == pytest.approx(
        (CHUNK - 1) / FS_HZ)
    # speed and vibration of a chunk carry the same stamp
    assert len({stamp_to_ns(m.header.stamp) for m in w.speed} & set(stamps)) >= 0.9 * len(stamps)
    status = twin_status(w)[-1]
    assert status['numerics'] == 'ok'
    assert float(status['lag_p50_ms']) < 20.0, status
    _, sig = pointcloud_arrays(w.signals[-1])
    assert len(sig['current_a']) == CHUNK // 10     # signals_rate_hz 5 kHz
