"""`bearing-twin demo` (what `make run` runs): the monitoring stack end to end, in real time.

twin_node and analysis_node start as separate processes on a healthy machine; partway through, the demo
sets the twin's `faults` parameter (what `ros2 param set` does) to an outer-race spall. Every verdict the
analysis node publishes on /diagnostics is printed as one line, then a summary. Exit 0 when the healthy
phase raised no fault flag and the spall was flagged as outer_race; 1 otherwise.
"""
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bearing_twin.errors import UserError

HELP = 'run twin + analysis in real time: healthy, then an outer-race spall; one line per verdict'

ANALYSIS_NICE = 5
LEVEL_NAMES = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}


def add_arguments(p):
    p.add_argument('--duration', type=float, default=28.0, metavar='S',
                   help='simulated (= wall) seconds to run after the twin is up (default 28)')
    p.add_argument('--fault-at', type=float, default=12.0, metavar='S',
                   help='when the spall appears, seconds after the start (default 12)')
    p.add_argument('--fault', default='outer_race parabolic length_mm=1.0 angle_deg=270',
                   help='the fault string set on the twin (default: a 1 mm parabolic outer-race spall)')
    p.add_argument('--scenario', default='healthy', help='model scenario of the twin (default: healthy)')
    p.add_argument('--domain-id', type=int, default=None,
                   help='ROS_DOMAIN_ID of the stack (default: a random one, so that it sees nothing else)')
    p.add_argument('--out', default='out', metavar='DIR',
                   help='where the demo writes its bag (demo.mcap) and rerun recording (demo.rrd); '
                        'default out/')


def level_name(level):
    v = level[0] if isinstance(level, (bytes, bytearray)) else int(level)
    return LEVEL_NAMES.get(v, str(v))


def values_of(status):
    from bearing_twin.wire.diagnostics import values_of as decode
    return decode(status)


def check_args(args):
    from bearing_twin.model.config import scenario_names
    from bearing_twin.model.faults import Fault
    if not 5.0 <= args.duration <= 3600.0:
        raise UserError(f'--duration {args.duration}: must be in [5, 3600] s')
    if not 1.0 <= args.fault_at < args.duration - 2.0:
        raise UserError(f'--fault-at {args.fault_at}: must be in [1, duration - 2) s')
    if args.scenario not in scenario_names():
        raise UserError(f'--scenario {args.scenario!r}: unknown; known: {", ".join(scenario_names())}')
    Fault.parse(args.fault)
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        raise UserError(f'--domain-id {args.domain_id}: must be in [0, 232]')
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f'--out {out}: not a directory')


def stack_domain_and_log(domain_id, what):
    """The stack's ROS_DOMAIN_ID (a random one unless given, so that it sees nothing else) and where
    its nodes log."""
    domain = domain_id if domain_id is not None else random.SystemRandom().randint(100, 200)
    return domain, Path(tempfile.mkdtemp(prefix=f'bearing_twin_{what}_')) / 'nodes.log'


def start_recorder(domain_id, log_path, bag_path):
    """The project's recorder on every topic of the stack, as `ros2 bag record --all` would."""
    from bearing_twin.ros.launch import ros_environment
    env = ros_environment(domain_id, log_path.parent / 'ros_log')
    log = open(log_path.with_name('recorder.log'), 'w')
    proc = subprocess.Popen([sys.executable, '-m', 'bearing_twin.ros.recorder', '-o', str(bag_path), '--all'],
                            env=env, stdout=log, stderr=subprocess.STDOUT)
    return proc, log


def stop_recorder(proc, log):
    """SIGINT: the recorder drains what DDS delivered and finishes the file."""
    proc.send_signal(signal.SIGINT)
    try:
        rc = proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        rc = proc.wait()
    log.close()
    return rc


def check_running(nodes, log_path):
    """A node of the stack that has exited ends the run with one error line."""
    gone = nodes.exited()
    if gone:
        raise UserError(f'{gone[0][0].executable} exited with {gone[0][1]}; see {log_path}')


def set_twin_faults(mon, faults):
    """Set the running twin's faults; a refusal ends the run with the twin's reason."""
    res = mon.set_parameters('/twin_node', faults=list(faults))[0]
    if not res.successful:
        raise UserError(f'the twin refused the fault: {res.reason}')


def start_stack(domain_id, log_path, twin_params, analysis_params, twin_nice=0):
    from bearing_twin.ros.launch import Monitor, NodeSet, NodeSpec, ros_environment
    env = ros_environment(domain_id, log_path.parent / 'ros_log')
    log = open(log_path, 'w')
    nodes = NodeSet([NodeSpec('twin_node', params=twin_params, nice=twin_nice),
                     # the twin has 20 ms of slack per tick, the analysis a whole hop (0.5 s)
                     NodeSpec('analysis_node', params=analysis_params, nice=ANALYSIS_NICE)],
                    env=env, stdout=log, stderr=subprocess.STDOUT).start()
    return nodes, log, Monitor(domain_id, name='demo')


def run(args) -> int:
    check_args(args)
    from bearing_twin.model.faults import Fault

    fault_location = Fault.parse(args.fault).location
    domain, log_path = stack_domain_and_log(args.domain_id, 'demo')
    print(f'demo: twin_node + analysis_node (ROS_DOMAIN_ID={domain}, logs {log_path}); scenario '
          f'{args.scenario}; at {args.fault_at:g} s: faults := [{args.fault!r}]', flush=True)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    bag_path, rrd_path = out_dir / 'demo.mcap', out_dir / 'demo.rrd'
    for stale in (bag_path, rrd_path):
        stale.unlink(missing_ok=True)
    recorder = start_recorder(domain, log_path, bag_path)
    nodes, log, mon = start_stack(domain, log_path, {'scenario': args.scenario}, {})
    verdicts = []          # (receipt wall ns, status)
    twin_status = []
    # set_ns: wall time the parameter was sent (detection delays count from it); inject_ns: the stamp of
    # the first sample with the fault, as the twin reports it (a twin that lags wall time under load
    # applies it to data stamped earlier than set_ns, so phases are told by the twin's stamp)
    state = {'inject_ns': None, 'set_ns': None}

    def on_diag(array):
        now = time.time_ns()
        for s in array.status:
            if s.name.endswith('/bearing'):
                verdicts.append((now, s))
                if twin_status:
                    print_line(now, s)
            elif s.name.endswith('/twin'):
                twin_status.append(values_of(s))
                if state['set_ns'] is not None and state['inject_ns'] is None \
                        and twin_status[-1].get('faults', 'none') != 'none':
                    state['inject_ns'] = int(twin_status[-1]['faults_since_ns'])

    def print_line(now, s):
        v = values_of(s)
        if 'verdict' not in v:
            print(f'{"":>7}  {level_name(s.level):5s}  {s.message}', flush=True)
            return
        t = (int(v['window_end_ns']) - stamp0()) * 1e-9
        inject = state['inject_ns']
        phase = ('fault being set' if state['set_ns'] is not None else 'healthy bearing') if inject is None \
            else 'healthy bearing' if int(v['window_end_ns']) < inject \
            else 'spall present' if int(v['window_start_ns']) > inject else 'spall entering the window'
        print(f'{t:6.1f} s  {level_name(s.level):5s}  {v["verdict"]:15s} '
              f'confidence {float(v["confidence"]):.2f}'
              f'  shaft {float(v["shaft_hz"]):5.2f} Hz  BPFO {float(v["bpfo_hz"]):6.2f} Hz'
              f'  v_rms {float(v.get("velocity_rms_mm_s", "nan")):.3f} mm/s (ISO {v.get("iso_zone", "?")})'
              f'  [{phase}]', flush=True)

    def stamp0():
        return int(twin_status[0]['stamp0_ns']) if twin_status else 0

    try:
        mon.subscribe('diagnostics', on_diag)
        if not mon.spin_until(lambda: twin_status, 60.0):
            raise UserError(f'twin_node did not report within 60 s; see {log_path}')
        start_wall = time.monotonic()
        while time.monotonic() - start_wall < args.duration:
            check_running(nodes, log_path)
            if state['set_ns'] is None and time.monotonic() - start_wall >= args.fault_at:
                state['set_ns'] = time.time_ns()
                set_twin_faults(mon, [args.fault])
                print(f'{(state["set_ns"] - stamp0()) * 1e-9:6.1f} s  -----  faults := [{args.fault}]',
                      flush=True)
            mon.spin_for(0.1)
    except KeyboardInterrupt:
        print('demo: interrupted', flush=True)
    finally:
        mon.close()
        rcs = nodes.stop()
        log.close()
        rcs.append(stop_recorder(*recorder))
    result = summary(verdicts, twin_status, state['inject_ns'], state['set_ns'], fault_location, rcs)
    write_recording(bag_path, rrd_path)
    return result


def write_recording(bag_path, rrd_path):
    """The demo's bag as a rerun recording next to it (headless: a file, no viewer needed)."""
    from bearing_twin.viz import record_bag
    if not bag_path.is_file():
        print(f'demo: no bag was written ({bag_path})', flush=True)
        return
    info = record_bag(bag_path, rrd_path)
    print(f'  bag: {bag_path} ({bag_path.stat().st_size / 1e6:.1f} MB); replay it with '
          f'`ros2 run bearing_twin player {bag_path}`', flush=True)
    print(f'  rerun recording: {info["rrd"]} ({info["verdicts"]} verdicts); '
          f'open it with `rerun {info["rrd"]}`', flush=True)


def summary(verdicts, twin_status, inject_ns, set_ns, location, rcs) -> int:
    """inject_ns: stamp of the first sample with the fault (the twin's report); set_ns: wall time the
    fault was sent."""
    rows = [(now, values_of(s)) for now, s in verdicts]
    rows = [(now, v) for now, v in rows if 'verdict' in v]
    before = [v['verdict'] for now, v in rows if inject_ns is None or int(v['window_end_ns']) < inject_ns]
    after = [(now, v) for now, v in rows if inject_ns is not None and int(v['window_start_ns']) > inject_ns]
    false_alarms = [x for x in before if x not in ('healthy',)]
    first = next(((now, v) for now, v in rows if set_ns is not None and now > set_ns
                  and v['verdict'] == location), None)
    times = sorted(float(v['analysis_time_ms']) for _, v in rows)
    print('\nsummary', flush=True)
    print(f'  verdicts: {len(rows)}; healthy phase: {len(before)} '
          f'({", ".join(f"{x} {before.count(x)}" for x in sorted(set(before))) or "none"}), '
          f'fault flags there: {len(false_alarms)}')
    if inject_ns is not None:
        print(f'  spall phase (windows after the injection): {len(after)}, of which {location}: '
              f'{sum(v["verdict"] == location for _, v in after)}')
        print('  detection: ' + (f'first {location} verdict {(first[0] - set_ns) * 1e-9:.2f} s after the '
                                 f'parameter was set' if first else f'no {location} verdict'))
    if times:
        print(f'  analysis time per update: median {times[len(times) // 2]:.1f} ms, max {times[-1]:.1f} ms')
    if twin_status:
        t = twin_status[-1]
        print(f'  twin: {t["chunks"]} chunks, lag p50 {float(t["lag_p50_ms"]):.1f} ms, p99 '
              f'{float(t["lag_p99_ms"]):.1f} ms, late chunks {t["late_chunks"]}, CPU '
              f'{float(t["cpu_per_sim_s"]) * 100:.0f} % of a core, numerics {t["numerics"]}')
    print(f'  nodes exited with {rcs}', flush=True)
    ok = inject_ns is not None and not false_alarms and first is not None and all(rc == 0 for rc in rcs)
    if not ok:
        print('demo: NOT as expected (see above)', flush=True)
    return 0 if ok else 1
