"""Two namespaced twins side by side do not cross-talk; realtime:=false runs fast and drives /clock."""
import pytest

from ros_helpers import statuses, twin_spec

pytestmark = [pytest.mark.ros, pytest.mark.slow]

A, B = '/line1/motor1', '/line1/motor2'


def test_two_namespaced_twins_do_not_cross_talk(ros_world):
    from std_msgs.msg import Float64
    w = ros_world
    speed = {ns: w.collect('speed', ns) for ns in (A, B)}
    vib = {ns: w.collect('vibration', ns) for ns in (A, B)}
    diag = w.collect('diagnostics')
    nodes = w.start(twin_spec(A, scenario='healthy', seed=1), twin_spec(B, scenario='healthy', seed=2))
    cmd = w.publisher('cmd_speed', A)
    w.wait(lambda: all(speed.values()) and all(vib.values()), 60.0, 'both twins publishing')
    w.wait_matched(cmd)
    assert w.node.count_publishers(f'{A}/bearing/vibration') == 1
    assert w.node.count_publishers(f'{B}/bearing/vibration') == 1
    assert w.node.count_subscribers('/cmd/speed') == 0

    cmd.publish(Float64(data=100.0))
    w.wait(lambda: abs(speed[A][-1].twist.angular.z - 100.0) < 2.0, 15.0, f'{A} at 100 rad/s')
    n_b = len(speed[B])
    w.wait(lambda: len(speed[B]) >= n_b + 50, 10.0, f'1 s more of {B}')
    assert all(abs(m.twist.angular.z - 157.0) < 1.0 for m in speed[B][n_b:]), 'B followed A'
    assert w.get_parameters(f'{B}/twin_node', 'speed_setpoint_rad_s') == [pytest.approx(157.0796, 1e-4)]
    # each twin reports its health under its own name on the global /diagnostics
    names = {s.name for s in statuses(diag, '/twin')}
    assert {f'{A}/twin', f'{B}/twin'} <= names
    assert w.stop(nodes) == [0, 0]


def test_realtime_false_runs_faster_than_real_time_and_publishes_clock(ros_world):
    """/clock follows the stamps of the chunks, and a use_sim_time node's clock follows /clock."""
    import time

    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from bearing_twin.wire.messages import stamp_to_ns
    w = ros_world
    follower = Node('sim_time_follower', context=w.context,
                    parameter_overrides=[Parameter('use_sim_time', Parameter.Type.BOOL, True)])
    w.executor.add_node(follower)
    try:
        clock = w.collect('clock')
        vib = w.collect('vibration')
        nodes = w.start(twin_spec(scenario='healthy', realtime=False), name='fast')
        w.wait(lambda: len(clock) >= 5, 60.0, '/clock')
        t0_wall, c0 = time.monotonic(), stamp_to_ns(clock[-1].clock)
        w.wait(lambda: stamp_to_ns(clock[-1].clock) - c0 >= 4e9, 30.0, '4 s of simulated time')
        rate = (stamp_to_ns(clock[-1].clock) - c0) * 1e-9 / (time.monotonic() - t0_wall)
        assert rate > 1.5, f'simulated/wall time rate {rate:.2f}'
        ticks = [stamp_to_ns(m.clock) for m in clock]
        assert all(b > a for a, b in zip(ticks, ticks[1:]))
        stamps = {stamp_to_ns(m.header.stamp) for m in vib if ticks[0] <= stamp_to_ns(m.header.stamp)
                  <= ticks[-1] - 20_000_000}
        # /clock = the end of each chunk: ticks whole chunks apart on the chunks' own grid. At this rate
        # the probe misses vibration messages and ticks independently, so only the grid and some pairs
        # (a chunk and the tick at its end both received) are certain to be seen.
        assert all((b - a) % 20_000_000 == 0 for a, b in zip(ticks, ticks[1:]))
        assert len(stamps) >= 10, f'only {len(stamps)} vibration chunks received'
        assert all((s - ticks[0]) % 20_000_000 == 0 for s in stamps), 'chunks off the /clock grid'
        assert len({t - 20_000_000 for t in ticks} & stamps) >= 5
        # simulated time started at the wall clock and runs faster: a follower is ahead of the wall
        now = follower.get_clock().now().nanoseconds
        # (within a few ticks of the probe's own /clock subscription, which the same executor serves)
        assert abs(now - ticks[-1]) < 0.2e9 and now - time.time_ns() > 0.5e9, 'follower not on /clock'
        assert w.stop(nodes) == [0]
    finally:
        follower.destroy_node()

