"""`bearing-twin bench-rerun`: CPU of rerun_bridge following the real-time twin, time of `view` of a bag.

1. twin_node (real time, 50 kHz), analysis_node and rerun_bridge --save run as separate processes in a
   private DDS domain (localhost). Once the bridge reports its first samples, the bridge process's CPU
   time (all threads, psutil) is measured over ``--follow-s`` seconds of wall time; the bridge's own
   status gives gaps and lag. Target: <= 15 % of one core.
2. A twin bag of ``--bag-s`` seconds is written (simulate) and `bearing-twin view BAG --rrd OUT.rrd` is
   timed as a user runs it (a fresh process, imports included). Target: <= 10 s for 60 s.
"""
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bearing_twin.errors import UserError

HELP = 'benchmark the rerun bridge (CPU at full twin rate) and `view` of a bag'
BRIDGE_TARGET_PERCENT = 15.0
VIEW_TARGET_S = 10.0


def add_arguments(p):
    p.add_argument('--follow-s', type=float, default=30.0, help='seconds the bridge follows the twin (30)')
    p.add_argument('--bag-s', type=float, default=60.0, help='length of the bag for `view` (60 s)')
    p.add_argument('--skip-bridge', action='store_true')
    p.add_argument('--skip-view', action='store_true')
    p.add_argument('--json', action='store_true', help='print one JSON object')


def _values(status):
    from bearing_twin.wire.diagnostics import values_of
    return values_of(status)


class DiagnosticsProbe:
    """A node in this process, in its own rclpy context, keeping the latest status of every name."""

    def __init__(self, domain_id, name='bench_rerun_probe'):
        import rclpy
        from rclpy.node import Node
        from diagnostic_msgs.msg import DiagnosticArray
        from bearing_twin.wire.topics import qos_profile
        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = Node(name, context=self.context)
        self.latest = {}         # full status name -> {key: value}
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on, qos_profile('diagnostics'))
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on(self, msg):
        for s in msg.status:
            self.latest[s.name] = _values(s)

    def value(self, name, key, default=-1):
        return self.latest.get(name, {}).get(key, default)

    def spin_for(self, seconds, procs=()):
        """Keep receiving over a span of wall time (a measurement, not a wait for something)."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            _check_alive(procs, 'while measuring')
            self.executor.spin_once(timeout_sec=min(0.1, max(0.0, deadline - time.monotonic())))

    def spin_until(self, cond, timeout_s, what, procs=()):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if cond():
                return
            _check_alive(procs, f'waiting for {what}')
            self.executor.spin_once(timeout_sec=0.1)
        if not cond():
            raise UserError(f'timed out after {timeout_s:.0f} s waiting for {what}')

    def close(self):
        self.node.destroy_node()
        self.executor.shutdown()
        self._rclpy.try_shutdown(context=self.context)


def _check_alive(procs, doing):
    for p in procs:
        if p.poll() is not None:
            raise UserError(f'a process exited {doing} (rc {p.returncode}): {" ".join(map(str, p.args[:4]))}')


def start_bridge(rrd, env, log_path, namespace=''):
    """rerun_bridge --save RRD as its own process (its own session: a Ctrl-C here does not reach it)."""
    cmd = [sys.executable, '-m', 'bearing_twin.ros.rerun_bridge', '--save', str(rrd)]
    if namespace:
        cmd += ['--ros-args', '-r', f'__ns:={namespace}']
    log = open(log_path, 'w')
    try:
        return subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True)
    finally:
        log.close()


def stop_bridge(proc, timeout_s=30):
    """SIGINT (the bridge flushes and prints its summary), then SIGKILL if it hangs; the return code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def exit_summary(log_path):
    for line in Path(log_path).read_text(errors='replace').splitlines():
        if line.startswith('{"rerun_bridge"'):
            return json.loads(line)['rerun_bridge']
    return None


def follow_twin(follow_s, workdir, startup_timeout_s=60.0, domain_id=None, twin_params=None):
    """Run twin, analysis and bridge; measure the bridge over ``follow_s`` s once it has data.

    Returns {'cpu_percent', 'wall_s', 'bridge_first'/'bridge' (its status at the start and end of the
    span), 'twin_first'/'twin', 'exit' (its exit summary), 'exit_code', 'rrd'}. Raises UserError when a
    process dies or nothing arrives.
    """
    import psutil
    from bearing_twin.ros.launch import NodeSet, NodeSpec, ros_environment

    workdir = Path(workdir)
    domain = domain_id if domain_id is not None else random.SystemRandom().randint(20, 200)
    env = ros_environment(domain, workdir / 'ros_log',
                          base={k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'})
    rrd = workdir / 'live.rrd'
    probe = DiagnosticsProbe(domain)
    log = open(workdir / 'nodes.log', 'w')
    specs = [NodeSpec('twin_node', params=dict(twin_params or {})), NodeSpec('analysis_node')]
    bridge = None
    try:
        with NodeSet(specs, env=env, stdout=log, stderr=subprocess.STDOUT) as nodes:
            bridge = start_bridge(rrd, env, workdir / 'bridge.log')
            procs = nodes.procs + [bridge]
            probe.spin_until(lambda: int(probe.value('/rerun_bridge', 'vibration_messages')) > 0
                             and '/twin' in probe.latest,
                             startup_timeout_s, 'the bridge\'s first samples and a status of the twin', procs)
            ps = psutil.Process(bridge.pid)
            c0, w0 = sum(ps.cpu_times()[:2]), time.monotonic()
            first, twin_first = dict(probe.latest['/rerun_bridge']), dict(probe.latest.get('/twin', {}))
            size_first = rrd.stat().st_size if rrd.exists() else 0
            probe.spin_for(follow_s, procs)
            c1, w1 = sum(ps.cpu_times()[:2]), time.monotonic()
            last, twin_last = dict(probe.latest['/rerun_bridge']), dict(probe.latest.get('/twin', {}))
            size_last = rrd.stat().st_size
            stop_bridge(bridge)
    finally:
        if bridge is not None:
            stop_bridge(bridge, timeout_s=5)
        log.close()
        probe.close()
    return {'cpu_percent': 100 * (c1 - c0) / (w1 - w0), 'wall_s': w1 - w0, 'bridge_first': first,
            'bridge': last, 'twin_first': twin_first, 'twin': twin_last,
            'exit': exit_summary(workdir / 'bridge.log'), 'exit_code': bridge.returncode, 'rrd': str(rrd),
            'rrd_bytes_first': size_first, 'rrd_bytes_last': size_last}


def time_view(bag_s, workdir):
    from bearing_twin.bags.twin_bag import write_twin_bag
    from bearing_twin.model.config import load_config
    from bearing_twin.model.twin import Twin
    workdir = Path(workdir)
    bag, rrd = workdir / 'bench.mcap', workdir / 'bench.rrd'
    t0 = time.perf_counter()
    write_twin_bag(Twin(load_config(scenario='default')), bag_s, bag)
    sim_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    cli = str(Path(sys.executable).parent / 'bearing-twin')
    r = subprocess.run([cli, 'view', str(bag), '--rrd', str(rrd), '--json'], capture_output=True, text=True,
                       timeout=600)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise UserError(f'view failed: {r.stderr.strip()}')
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    return {'bag_s': bag_s, 'simulate_s': sim_s, 'view_wall_s': wall, 'view_in_process_s': summary['seconds'],
            'bag_bytes': bag.stat().st_size, 'rrd_bytes': rrd.stat().st_size,
            'vibration_samples': summary['rows'].get('twin/accel', 0), 'verdicts': summary['verdicts']}


def run(args):
    import platform
    import psutil
    if args.follow_s <= 0 or args.bag_s <= 0:
        raise UserError('--follow-s and --bag-s must be positive')
    out = {'machine': f'{platform.processor() or platform.machine()}, {psutil.cpu_count()} cores',
           'load_average_1min': os.getloadavg()[0]}
    with tempfile.TemporaryDirectory(prefix='bench_rerun_') as tmp:
        if not args.skip_bridge:
            f = follow_twin(args.follow_s, tmp)
            b = f['bridge']
            out['bridge'] = {'cpu_percent_of_one_core': f['cpu_percent'], 'measured_s': f['wall_s'],
                             'target_percent': BRIDGE_TARGET_PERCENT,
                             'gaps': int(b['gaps']), 'lag_p50_ms': float(b['lag_p50_ms']),
                             'lag_p99_ms': float(b['lag_p99_ms']), 'lag_max_ms': float(b['lag_max_ms']),
                             'twin_lag_p99_ms': float(f['twin'].get('lag_p99_ms', 'nan')),
                             'vibration_messages': int(b['vibration_messages'])}
            # what the viewer is sent: the growth of the bridge's .rrd over the span, per second of data
            # time (the recent full-rate window it adds at exit is a fixed cost, left out here)
            span_s = (int(b['vibration_end_ns']) - int(f['bridge_first']['vibration_end_ns'])) * 1e-9
            grown = f['rrd_bytes_last'] - f['rrd_bytes_first']
            out['bridge'].update({'rrd_bytes_grown': grown, 'data_s': span_s,
                                  'rrd_bytes_at_exit': Path(f['rrd']).stat().st_size,
                                  'mb_per_s': grown / 1e6 / span_s if span_s > 0 else float('nan')})
        if not args.skip_view:
            v = time_view(args.bag_s, tmp)
            v['target_s'] = VIEW_TARGET_S
            out['view'] = v
    if args.json:
        print(json.dumps(out))
        return 0
    print(f'machine: {out["machine"]}, load average {out["load_average_1min"]:.2f}')
    if 'bridge' in out:
        b = out['bridge']
        print(f'bridge following the real-time twin for {b["measured_s"]:.1f} s: '
              f'CPU {b["cpu_percent_of_one_core"]:.1f} % of one core '
              f'(target <= {BRIDGE_TARGET_PERCENT:g} %), '
              f'gaps {b["gaps"]}, lag p50 {b["lag_p50_ms"]:.0f} ms, p99 {b["lag_p99_ms"]:.0f} ms '
              f'(twin\'s own lag p99 {b["twin_lag_p99_ms"]:.0f} ms)')
        print(f'bridge recording: {b["rrd_bytes_grown"] / 1e6:.1f} MB over {b["data_s"]:.1f} s of data, '
              f'{b["mb_per_s"]:.2f} MB/s, {b["mb_per_s"] * 3.6:.1f} GB per hour '
              f'({b["rrd_bytes_at_exit"] / 1e6:.1f} MB at exit)')
    if 'view' in out:
        v = out['view']
        print(f'view of a {v["bag_s"]:g} s bag: {v["view_wall_s"]:.2f} s wall '
              f'({v["view_in_process_s"]:.2f} s after imports; target <= {VIEW_TARGET_S:g} s), '
              f'{v["rrd_bytes"] / 1e6:.0f} MB .rrd from {v["bag_bytes"] / 1e6:.0f} MB bag')
    return 0
