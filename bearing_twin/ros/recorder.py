"""`ros2 run bearing_twin recorder -o FILE.mcap [TOPIC ...] [--all]`: record topics into an MCAP bag.

Subscriptions are raw (serialized CDR bytes go from DDS into the file, no decoding), so any type is
recorded at little CPU cost. A topic named on the command line is subscribed as soon as a publisher
appears (its type is taken from the graph); with --all every topic seen is. The subscription QoS is
adapted to the publishers (reliable only if all offer it, transient_local likewise) and their offered
profiles are stored with the channel, as rosbag2 does, so the player can offer the same.

SIGINT/SIGTERM: messages already received are written, then the bag is finished (summary, statistics).
SIGKILL: every chunk completed so far is on disk (chunks are written unbuffered and at least every
--flush-interval-s seconds); bearing_twin.bags.reader recovers them.
"""
import argparse
import signal
import sys
import threading
import time

from bearing_twin.errors import UserError

NODE_NAME = 'bearing_twin_recorder'
INFINITE_NS = 9223372036854775807
HIDDEN_PREFIX = '_'
DRAIN_S = 0.5


def duration_dict(d) -> dict:
    ns = int(d.nanoseconds)
    if ns <= 0 or ns >= INFINITE_NS:  # 0 means 'unspecified' in rmw: the default, infinite
        return {'sec': 9223372036, 'nsec': 854775807}
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def profile_dict(q) -> dict:
    """An rclpy QoSProfile as the plain dict bearing_twin.bags.qos stores (rosbag2's field names)."""
    def name(policy):
        return policy.name.lower()
    return {'history': name(q.history), 'depth': int(q.depth), 'reliability': name(q.reliability),
            'durability': name(q.durability), 'deadline': duration_dict(q.deadline),
            'lifespan': duration_dict(q.lifespan), 'liveliness': name(q.liveliness),
            'liveliness_lease_duration': duration_dict(q.liveliness_lease_duration),
            'avoid_ros_namespace_conventions': bool(q.avoid_ros_namespace_conventions)}


def parse_args(argv):
    p = argparse.ArgumentParser(prog='recorder', description='Record ROS 2 topics into an MCAP bag '
                                '(rosbag2 layout).')
    p.add_argument('-o', '--output', required=True, help='bag file to write (.mcap)')
    p.add_argument('topics', nargs='*', help='topics to record (relative names follow the namespace)')
    p.add_argument('--all', action='store_true', help='record every topic that appears')
    p.add_argument('--chunk-bytes', type=int, default=1 << 20, help='uncompressed chunk size (default 1 MiB)')
    p.add_argument('--flush-interval-s', type=float, default=1.0,
                   help='finish a chunk at least this often, bounding what a SIGKILL loses (default 1 s)')
    p.add_argument('--depth', type=int, default=1000, help='subscription queue depth (default 1000)')
    args = p.parse_args(argv)
    if not args.topics and not args.all:
        p.error('name at least one topic or give --all')
    if not args.output.endswith('.mcap'):
        p.error('-o: the bag file name must end in .mcap')
    if args.chunk_bytes < 1024 or args.flush_interval_s <= 0 or args.depth < 1:
        p.error('--chunk-bytes >= 1024, --flush-interval-s > 0 and --depth >= 1 are required')
    return args


class Recorder:
    def __init__(self, node, writer, topics, record_all, depth):
        self.node = node
        self.writer = writer
        self.wanted = {node.resolve_topic_name(t) for t in topics}
        self.record_all = record_all
        self.depth = depth
        self.subscriptions = {}
        self.count = 0
        self.discover()
        self.timer = node.create_timer(0.1, self.discover)

    def discover(self):
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self.subscriptions:
                continue
            if not (topic in self.wanted or (self.record_all and not any(
                    part.startswith(HIDDEN_PREFIX) for part in topic.split('/')))):
                continue
            infos = self.node.get_publishers_info_by_topic(topic)
            if not infos:
                continue  # only subscribers so far: no offered QoS to adapt to yet
            if len(types) != 1:
                self.node.get_logger().warning(f'{topic}: several types {types}; not recorded')
                self.subscriptions[topic] = None
                continue
            self.subscribe(topic, types[0], infos)

    def subscribe(self, topic, type_name, infos):
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from bearing_twin.wire.topics import msg_class
        try:
            cls = msg_class(type_name)
            self.writer.add_topic(topic, type_name, [profile_dict(i.qos_profile) for i in infos])
        except UserError as exc:
            self.node.get_logger().warning(f'{topic}: not recorded ({exc})')
            self.subscriptions[topic] = None
            return
        reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
        latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=self.depth,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
        clock = self.node.get_clock()

        def on_message(data, info, topic=topic):
            self.writer.write(topic, data, clock.now().nanoseconds, info.get('source_timestamp'))
            self.count += 1

        self.subscriptions[topic] = self.node.create_subscription(cls, topic, on_message, qos, raw=True)
        print(f'recorder: recording {topic} ({type_name})', file=sys.stderr, flush=True)


def main(args=None):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from rclpy.utilities import remove_ros_args
    from bearing_twin.bags.writer import BagWriter

    argv = remove_ros_args(args if args is not None else sys.argv)[1:]
    opts = parse_args(argv)
    stop = threading.Event()

    def on_signal(signum, frame):
        stop.set()

    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    writer = None
    try:
        writer = BagWriter(opts.output, chunk_bytes=opts.chunk_bytes, flush_interval_s=opts.flush_interval_s)
        node = rclpy.create_node(NODE_NAME)
        rec = Recorder(node, writer, opts.topics, opts.all, opts.depth)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.1)
        # what DDS already delivered to our readers is still taken and written before the file closes;
        # bounded, because publishers that keep going would keep it busy for ever
        deadline = time.monotonic() + DRAIN_S
        before = -1
        while before != rec.count and time.monotonic() < deadline:
            before = rec.count
            for _ in range(20):
                executor.spin_once(timeout_sec=0.005)
        writer.close()
        print(f'recorder: wrote {rec.count} messages on {sum(1 for s in rec.subscriptions.values() if s)} '
              f'topics to {opts.output}', file=sys.stderr, flush=True)
        return 0
    except UserError as exc:
        print(f'recorder: error: {exc}', file=sys.stderr)
        if writer is not None:
            writer.discard()
        return 2
    finally:
        if writer is not None and not writer.closed:
            writer.close()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
