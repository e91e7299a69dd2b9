"""`ros2 run bearing_twin player FILE.mcap [--rate X] [--loop] [--start S] [--topics ...] [--clock]`.

Republishes a bag's serialized messages (no decoding) at their recorded log-time spacing divided by
--rate, each topic with the QoS its recording offered (the first offered profile stored in the bag).
--clock publishes /clock with the bag's time (at --clock-hz and before every message), so nodes with
use_sim_time follow the bag. At the end it waits for reliable subscribers to acknowledge everything.
"""
import argparse
import signal
import sys
import threading
import time

from bearing_twin.errors import UserError

NODE_NAME = 'bearing_twin_player'
MIN_DEPTH = 1000


def qos_from_dict(p: dict):
    """The rclpy QoSProfile for a profile stored in a bag (finite deadline/lifespan/lease kept)."""
    from rclpy.duration import Duration
    from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                           ReliabilityPolicy)
    rel = {'reliable': ReliabilityPolicy.RELIABLE, 'best_effort': ReliabilityPolicy.BEST_EFFORT}
    dur = {'volatile': DurabilityPolicy.VOLATILE, 'transient_local': DurabilityPolicy.TRANSIENT_LOCAL}
    hist = {'keep_last': HistoryPolicy.KEEP_LAST, 'keep_all': HistoryPolicy.KEEP_ALL}
    # The depth is a local buffer, not matched between endpoints (and DDS discovery does not carry
    # it, so recorded profiles often say 'unknown'/0, as rosbag2's do): it is raised to MIN_DEPTH so
    # that a reliable topic replayed at 10x does not overwrite samples not yet acknowledged.
    depth = max(int(p.get('depth', 0) or 0), MIN_DEPTH)
    q = QoSProfile(history=hist.get(p.get('history'), HistoryPolicy.KEEP_LAST), depth=depth,
                   reliability=rel.get(p.get('reliability'), ReliabilityPolicy.RELIABLE),
                   durability=dur.get(p.get('durability'), DurabilityPolicy.VOLATILE))
    for key in ('deadline', 'lifespan', 'liveliness_lease_duration'):
        d = p.get(key) or {}
        if d and int(d.get('sec', 0)) < 9223372036:
            setattr(q, key, Duration(seconds=int(d['sec']), nanoseconds=int(d['nsec'])))
    if p.get('liveliness') == 'manual_by_topic':
        q.liveliness = LivelinessPolicy.MANUAL_BY_TOPIC
    return q


def parse_args(argv):
    p = argparse.ArgumentParser(prog='player', description='Play an MCAP bag back onto ROS 2 topics.')
    p.add_argument('bag', help='bag file (.mcap)')
    p.add_argument('--rate', type=float, default=1.0, help='playback speed factor (default 1)')
    p.add_argument('--loop', action='store_true', help='play again from the start when done')
    p.add_argument('--start', type=float, default=0.0, help='skip the first S seconds of the bag')
    p.add_argument('--topics', nargs='+', help='play only these topics')
    p.add_argument('--clock', action='store_true', help='publish /clock from the bag time')
    p.add_argument('--clock-hz', type=float, default=40.0, help='/clock rate between messages (default 40)')
    p.add_argument('--wait-subscribers', type=float, default=0.0, metavar='TIMEOUT_S',
                   help='before playing, wait up to this long until every topic has a subscriber')
    p.add_argument('--recover', action='store_true',
                   help='play the complete chunks of a bag whose recorder was killed')
    a = p.parse_args(argv)
    if not (a.rate > 0 and a.rate < 1e6):
        p.error('--rate must be a positive factor')
    if a.start < 0 or a.clock_hz <= 0 or a.wait_subscribers < 0:
        p.error('--start >= 0, --clock-hz > 0 and --wait-subscribers >= 0 are required')
    return a


class Player:
    def __init__(self, node, bag, topics, clock, clock_hz, stop):
        from bearing_twin.wire.topics import msg_class
        self.node, self.bag, self.stop = node, bag, stop
        names = sorted(bag.topics) if not topics else [node.resolve_topic_name(t) for t in topics]
        missing = [t for t in names if t not in bag.topics]
        if missing:
            raise UserError(f'{bag.path}: no topic {", ".join(missing)} in the bag (topics: '
                            f'{", ".join(sorted(bag.topics))})')
        self.publishers = {}
        for t in names:
            info = bag.topics[t]
            profile = info.qos_profiles[0] if info.qos_profiles else {}
            self.publishers[t] = node.create_publisher(msg_class(info.type), t, qos_from_dict(profile))
        self.clock_pub = None
        if clock:
            from rosgraph_msgs.msg import Clock
            self.clock_pub = node.create_publisher(Clock, '/clock', 10)
        self.clock_period = 1.0 / clock_hz
        self.published = 0

    def wait_for_subscribers(self, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not self.stop.is_set():
            if all(p.get_subscription_count() > 0 for p in self.publishers.values()):
                return True
            self.stop.wait(0.02)
        return False

    def _clock(self, bag_ns):
        from rosgraph_msgs.msg import Clock
        from bearing_twin.wire.messages import ns_to_stamp
        self.clock_pub.publish(Clock(clock=ns_to_stamp(bag_ns)))

    def play_once(self, rate, start_s):
        start_ns = self.bag.start_ns + int(start_s * 1e9)
        wall0 = bag0 = None
        next_tick = None
        for m in self.bag.messages(topics=list(self.publishers), start_ns=start_ns):
            if self.stop.is_set():
                return False
            if wall0 is None:
                wall0, bag0, next_tick = time.monotonic(), m.log_time_ns, time.monotonic()
            target = wall0 + (m.log_time_ns - bag0) / 1e9 / rate
            while self.clock_pub is not None and next_tick < target and not self.stop.is_set():
                self.stop.wait(max(0.0, next_tick - time.monotonic()))
                self._clock(bag0 + int((next_tick - wall0) * rate * 1e9))
                next_tick += self.clock_period
            delay = target - time.monotonic()
            if delay > 0 and self.stop.wait(delay):
                return False
            if self.clock_pub is not None:
                self._clock(m.log_time_ns)
            self.publishers[m.topic].publish(m.data)
            self.published += 1
        return True

    def wait_acked(self, timeout_s=5.0):
        from rclpy.duration import Duration
        from rclpy.qos import ReliabilityPolicy
        for p in self.publishers.values():
            if p.qos_profile.reliability == ReliabilityPolicy.RELIABLE and p.get_subscription_count():
                p.wait_for_all_acked(Duration(seconds=timeout_s))


def main(args=None):
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from rclpy.utilities import remove_ros_args
    from bearing_twin.bags.reader import open_bag

    argv = remove_ros_args(args if args is not None else sys.argv)[1:]
    opts = parse_args(argv)
    stop = threading.Event()
    try:
        bag = open_bag(opts.bag, recover=opts.recover)
    except UserError as exc:
        print(f'player: error: {exc}', file=sys.stderr)
        return 2
    if bag.recovery is not None:
        print(f'player: recovered {bag.recovery.describe(bag.duration_s)}', file=sys.stderr)
    if bag.message_count == 0:
        print(f'player: error: {opts.bag}: the bag holds no messages', file=sys.stderr)
        return 2
    if opts.start >= bag.duration_s and bag.duration_s > 0:
        print(f'player: error: --start {opts.start} is past the end of the bag ({bag.duration_s:.2f} s)',
              file=sys.stderr)
        return 2

    def on_signal(signum, frame):
        stop.set()

    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    try:
        node = rclpy.create_node(NODE_NAME)
        player = Player(node, bag, opts.topics, opts.clock, opts.clock_hz, stop)
        if opts.wait_subscribers > 0 and not player.wait_for_subscribers(opts.wait_subscribers):
            print(f'player: warning: not every topic has a subscriber after {opts.wait_subscribers} s; '
                  'playing anyway', file=sys.stderr)
        print(f'player: playing {bag.message_count} messages ({bag.duration_s:.2f} s) at {opts.rate:g}x',
              file=sys.stderr, flush=True)
        t0 = time.monotonic()
        while player.play_once(opts.rate, opts.start) and opts.loop:
            pass
        print(f'player: published {player.published} messages in {time.monotonic() - t0:.2f} s',
              file=sys.stderr, flush=True)
        # reliable samples still in flight would be lost if the process left now
        player.wait_acked()
        return 0
    except UserError as exc:
        print(f'player: error: {exc}', file=sys.stderr)
        return 2
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
