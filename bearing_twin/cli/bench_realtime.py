"""`bearing-twin bench-realtime`: twin + analysis in real time for a while, and the figures of docs/ros.md.

The nodes run as separate processes, as in production; this process only listens (vibration stamps,
/diagnostics) and toggles an outer-race spall through the twin's `faults` parameter every --cycle
seconds (healthy for the first half of each cycle, faulty for the second), so that one run gives several
detection delays. Figures: twin CPU per simulated second (its own process time), tick lag p50/p99/max
and late chunks (the twin's own clock), dropped samples (gaps in the received stamps), analysis time per
update, end-to-end delay from a chunk's first sample to the first verdict whose window holds the chunk,
detection delay after each injection and false alarms in the healthy spans.

Side by side with the nodes, a bare Python loop paced to the same chunk deadlines (no ROS, no model:
sleep to the deadline, note how late it woke) gives the machine's own floor for the tick lag in the
same run: the twin cannot be on time more often than the scheduler lets any process be.
"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from bearing_twin.errors import UserError
from bearing_twin.percentile import percentile as pct

HELP = 'run twin + analysis in real time and print lag, CPU, drops, analysis time and detection delay'


def add_arguments(p):
    p.add_argument('--duration', type=float, default=120.0, metavar='S', help='wall seconds (default 120)')
    p.add_argument('--cycle', type=float, default=20.0, metavar='S',
                   help='fault toggling period: healthy half, outer-race spall half (default 20)')
    p.add_argument('--speed-rpm', type=float, default=1500.0, help='shaft speed set-point (default 1500)')
    p.add_argument('--fault', default='outer_race parabolic length_mm=1.0 angle_deg=270')
    p.add_argument('--domain-id', type=int, default=None, help='ROS_DOMAIN_ID (default: random)')
    p.add_argument('--chunk-period', type=float, default=None, metavar='S',
                   help="the twin's chunk_period_s (default: the node's, 0.02 s)")
    p.add_argument('--twin-nice', type=int, default=0, metavar='N',
                   help='nice value of the twin process; negative (root only) gives it precedence over '
                        'other load on the machine (default 0)')
    p.add_argument('--json', default='', metavar='FILE', help='also write the figures as JSON')


def paced_loop_lags(period_s, duration_s, lags=None):
    """Wake-up lateness (s) of a loop that sleeps to deadlines period_s apart for duration_s, appended
    to lags (so that an interrupted loop keeps what it measured)."""
    lags = [] if lags is None else lags
    t0 = time.monotonic()
    for k in range(1, int(duration_s / period_s) + 1):
        due = t0 + k * period_s
        while (left := due - time.monotonic()) > 0:
            time.sleep(left)
        lags.append(time.monotonic() - due)
    return lags


def _paced_probe_main(period_s, duration_s):
    import signal
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    lags = []
    try:
        paced_loop_lags(period_s, duration_s, lags)
    except KeyboardInterrupt:   # the bench was interrupted: report the deadlines seen so far
        pass
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    if lags:
        print(json.dumps({'ticks': len(lags), 'lag_p50_ms': pct(lags, 50) * 1e3,
                          'lag_p99_ms': pct(lags, 99) * 1e3, 'lag_max_ms': max(lags) * 1e3,
                          'late': sum(lag > period_s for lag in lags)}), flush=True)


def _start_paced_probe(period_s, duration_s):
    code = (f'from bearing_twin.cli.bench_realtime import _paced_probe_main; '
            f'_paced_probe_main({period_s!r}, {duration_s!r})')
    return subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE, text=True)


def _paced_probe_result(proc, stop_now):
    if stop_now and proc.poll() is None:
        proc.terminate()
    try:
        out, _ = proc.communicate(timeout=30)
        return json.loads(out)
    except (subprocess.TimeoutExpired, ValueError):
        proc.kill()
        proc.wait()
        return None


def check_args(args):
    if not 10.0 <= args.duration <= 7200.0:
        raise UserError(f'--duration {args.duration}: must be in [10, 7200] s')
    if not 2.0 <= args.cycle <= args.duration:
        raise UserError(f'--cycle {args.cycle}: must be in [2, duration] s')
    if not 60.0 <= args.speed_rpm <= 6000.0:
        raise UserError(f'--speed-rpm {args.speed_rpm}: must be in [60, 6000]')
    if args.chunk_period is not None and not 0.001 <= args.chunk_period <= 1.0:
        raise UserError(f'--chunk-period {args.chunk_period}: must be in [0.001, 1] s')
    if not -20 <= args.twin_nice <= 19:
        raise UserError(f'--twin-nice {args.twin_nice}: must be in [-20, 19]')


class _Listener:
    """What this process hears of the stack: vibration stamps, the analysis' verdicts, the twin's health."""

    def __init__(self):
        self.chunks = []          # (stamp ns, samples)
        self.verdicts = []        # (receipt wall ns, values)
        self.twin = []            # (receipt wall ns, values)

    def on_vibration(self, msg):
        from bearing_twin.wire.messages import stamp_to_ns
        self.chunks.append((stamp_to_ns(msg.header.stamp), int(msg.width) * int(msg.height)))

    def on_diag(self, array):
        from bearing_twin.cli.demo import values_of
        now = time.time_ns()
        for s in array.status:
            if s.name.endswith('/bearing') and any(kv.key == 'verdict' for kv in s.values):
                self.verdicts.append((now, values_of(s)))
            elif s.name.endswith('/twin'):
                self.twin.append((now, values_of(s)))


def _toggle_faults(args, nodes, mon, log_path, start, events):
    """Healthy for the first half of each cycle, faulty for the second, until --duration has passed since
    start (monotonic s); events gets (wall ns when the parameter reply came, 'inject' | 'remove')."""
    from bearing_twin.cli.demo import check_running, set_twin_faults
    faulty = False
    while (elapsed := time.monotonic() - start) < args.duration:
        check_running(nodes, log_path)
        want = (elapsed % args.cycle) >= args.cycle / 2
        if want != faulty and (not want or args.duration - elapsed > args.cycle / 4):
            set_twin_faults(mon, [args.fault] if want else [])
            events.append((time.time_ns(), 'inject' if want else 'remove'))
            faulty = want
        mon.spin_for(0.05)


def run(args) -> int:
    import math
    from bearing_twin.cli.demo import stack_domain_and_log, start_stack
    from bearing_twin.model.faults import Fault

    check_args(args)
    location = Fault.parse(args.fault).location
    domain, log_path = stack_domain_and_log(args.domain_id, 'bench')
    print(f'bench-realtime: {args.duration:g} s, fault toggled every {args.cycle / 2:g} s at '
          f'{args.speed_rpm:g} rpm (ROS_DOMAIN_ID={domain}, logs {log_path})', flush=True)
    probe, paced = None, None
    twin_params = {'scenario': 'healthy', 'speed_setpoint_rad_s': args.speed_rpm * math.pi / 30}
    if args.chunk_period is not None:
        twin_params['chunk_period_s'] = args.chunk_period
    nodes, log, mon = start_stack(domain, log_path, twin_params, {}, twin_nice=args.twin_nice)
    heard = _Listener()
    twin = heard.twin
    events = []
    try:
        mon.subscribe('vibration', heard.on_vibration)
        mon.subscribe('diagnostics', heard.on_diag)
        if not mon.spin_until(lambda: twin, 60.0):
            raise UserError(f'twin_node did not report within 60 s; see {log_path}')
        start = time.monotonic()
        probe = _start_paced_probe(float(twin[-1][1].get('chunk_period_s', 0.02)), args.duration)
        _toggle_faults(args, nodes, mon, log_path, start, events)
        n_twin = len(twin)
        mon.spin_until(lambda: len(twin) > n_twin, 5.0)   # the twin's figures up to the end
    except KeyboardInterrupt:
        print('bench-realtime: interrupted; figures so far', flush=True)
    finally:
        mon.close()
        rcs = nodes.stop()
        log.close()
        if probe is not None:
            paced = _paced_probe_result(probe, stop_now=time.monotonic() - start < args.duration)
    fig = figures(heard.chunks, heard.verdicts, twin, events, location)
    fig['paced_loop'] = paced
    fig['node_exit_codes'] = rcs
    fig['twin_nice'] = args.twin_nice
    fig['load_average_1_5_15'] = list(os.getloadavg())
    report(fig, args)
    if args.json:
        Path(args.json).write_text(json.dumps(fig, indent=2) + '\n')
    return 0


def figures(chunks, verdicts, twin, events, location) -> dict:
    """Every figure of the run, from what the listener heard and the fault events."""
    last = twin[-1][1] if twin else {}
    fs = float(last.get('sample_rate_hz', 'nan'))
    out = _twin_figures(twin, last)
    out.update(_drop_figures(chunks, fs))
    out.update(_analysis_figures(verdicts))
    out.update(_delay_figures(chunks, verdicts, fs))
    out.update(_detection_figures(events, verdicts, location, twin))
    return out


def _twin_figures(twin, last) -> dict:
    out = {}
    # CPU over the steady part: from the first status after 5 s of simulated time to the last
    steady = [v for _, v in twin if float(v['sim_time_s']) >= 5.0]
    if len(steady) >= 2:
        a, b = steady[0], steady[-1]
        out['twin_cpu_per_sim_s'] = (float(b['cpu_s']) - float(a['cpu_s'])) / (
            float(b['sim_time_s']) - float(a['sim_time_s']))
    for k in ('lag_p50_ms', 'lag_p99_ms', 'lag_max_ms', 'late_chunks', 'chunks', 'samples', 'sim_time_s',
              'chunk_period_s', 'numerics', 'cpu_per_sim_s'):
        if k in last:
            out['twin_' + k] = last[k] if k == 'numerics' else float(last[k])
    return out


def _drop_figures(chunks, fs) -> dict:
    """Every received chunk must start where the previous one ended."""
    gaps, dropped, duplicated = 0, 0, 0
    for (s0, n0), (s1, _) in zip(chunks, chunks[1:]):
        expected = s0 + round(n0 * 1e9 / fs)
        if abs(s1 - expected) > 0.5e9 / fs:
            gaps += 1
            missing = round((s1 - expected) * fs / 1e9)
            dropped += max(0, missing)
            duplicated += max(0, -missing)
    return dict(received_chunks=len(chunks), received_samples=sum(n for _, n in chunks),
                stamp_gaps=gaps, dropped_samples=dropped, repeated_samples=duplicated)


def _analysis_figures(verdicts) -> dict:
    times = [float(v['analysis_time_ms']) for _, v in verdicts]
    return dict(analysis_updates=len(times), analysis_ms_mean=sum(times) / len(times) if times else None,
                analysis_ms_p50=pct(times, 50), analysis_ms_p99=pct(times, 99),
                analysis_ms_max=max(times) if times else None)


def _delay_figures(chunks, verdicts, fs) -> dict:
    """End-to-end: chunk first sample -> receipt of the first verdict whose window ends after the chunk."""
    ends = [(int(v['window_end_ns']), now) for now, v in verdicts]
    delays, j = [], 0
    for s, n in chunks:
        e = s + round(n * 1e9 / fs)
        while j < len(ends) and ends[j][0] < e:
            j += 1
        if j == len(ends):
            break
        delays.append((ends[j][1] - s) * 1e-9)
    news = [(now - int(v['window_end_ns'])) * 1e-9 for now, v in verdicts]
    return dict(e2e_delay_s_p50=pct(delays, 50), e2e_delay_s_p99=pct(delays, 99),
                e2e_delay_s_max=max(delays) if delays else None,
                e2e_delay_s_min=min(delays) if delays else None,
                newest_sample_to_verdict_s_p50=pct(news, 50))


def _change_stamps(events, twin):
    """Each fault change at the twin's own stamp of it (faults_since_ns of its first status with the new
    faults), else at the wall time of the parameter reply. The twin applies a change from the next chunk
    it computes, whose stamp can lie before the reply: spans by wall time would count the windows that
    hold those samples as healthy."""
    out, since = [], 0
    for t_ev, kind in events:
        faulty = kind == 'inject'
        s = next((v for now, v in twin if now >= since and 'faults_since_ns' in v
                  and (v.get('faults', 'none') != 'none') == faulty), None)
        out.append(int(s['faults_since_ns']) if s else t_ev)
        since = t_ev
    return out


def _detection_figures(events, verdicts, location, twin=()) -> dict:
    """Delay from each injection (removal) to the first verdict of the fault (of healthy), from the wall
    time of the parameter reply; false alarms: a fault verdict on a window wholly inside a healthy span,
    the spans bounded by the twin's stamps of the changes."""
    detections, recoveries = [], []
    for k, (t_ev, kind) in enumerate(events):
        t_next = events[k + 1][0] if k + 1 < len(events) else float('inf')
        target = location if kind == 'inject' else 'healthy'
        hit = next((now for now, v in verdicts if t_ev < now < t_next and v['verdict'] == target), None)
        (detections if kind == 'inject' else recoveries).append(None if hit is None else (hit - t_ev) * 1e-9)
    stamped = [(t, kind) for t, (_, kind) in zip(_change_stamps(events, twin), events)]
    healthy_spans, prev = [], (0, 'remove')
    for ev in stamped + [(2 ** 63, 'inject')]:
        if prev[1] == 'remove':
            healthy_spans.append((prev[0], ev[0]))
        prev = ev
    false_alarms = sum(1 for _, v in verdicts if v['verdict'] not in ('healthy', 'unclear') and any(
        a < int(v['window_start_ns']) and int(v['window_end_ns']) < b for a, b in healthy_spans))
    return dict(injections=len(detections), detection_delay_s=detections, recovery_delay_s=recoveries,
                false_alarms=false_alarms,
                unclear_verdicts=sum(1 for _, v in verdicts if v['verdict'] == 'unclear'))


def report(f, args):
    def g(k, fmt='{:.1f}'):
        v = f.get(k)
        return 'n/a' if v is None else (fmt.format(v) if isinstance(v, (int, float)) else str(v))
    det = [d for d in f['detection_delay_s'] if d is not None]
    rec = [d for d in f['recovery_delay_s'] if d is not None]
    chunk_ms = f.get('twin_chunk_period_s', float('nan')) * 1e3
    lines = [
        f'twin CPU per simulated second   {g("twin_cpu_per_sim_s", "{:.3f}")} s '
        f'({f.get("twin_cpu_per_sim_s", float("nan")) * 100:.0f} % of one core; target <= 30 %)',
        f'tick lag p50 / p99 / max        {g("twin_lag_p50_ms")} / {g("twin_lag_p99_ms")} / '
        f'{g("twin_lag_max_ms")} ms (chunk {chunk_ms:g} ms; target p99 < one chunk)',
        f'late chunks                     {g("twin_late_chunks", "{:.0f}")} of {g("twin_chunks", "{:.0f}")}',
        f'machine floor, same run         {_floor(f.get("paced_loop"), f.get("twin_lag_p99_ms"))}',
        f'dropped samples                 {f["dropped_samples"]} (stamp gaps {f["stamp_gaps"]}, repeated '
        f'{f["repeated_samples"]}; {f["received_samples"]} samples in {f["received_chunks"]} chunks '
        f'received)',
        f'analysis time per update        mean {g("analysis_ms_mean")} ms, p50 {g("analysis_ms_p50")}, p99 '
        f'{g("analysis_ms_p99")}, max {g("analysis_ms_max")} ms over {f["analysis_updates"]} updates '
        f'(target <= 50 ms)',
        f'end-to-end delay (chunk start -> verdict) p50 {g("e2e_delay_s_p50", "{:.3f}")} s, p99 '
        f'{g("e2e_delay_s_p99", "{:.3f}")} s, min {g("e2e_delay_s_min", "{:.3f}")}, max '
        f'{g("e2e_delay_s_max", "{:.3f}")} s',
        f'detection delay after injection {", ".join(f"{d:.2f}" for d in det) or "none"} s '
        f'({len(det)} of {f["injections"]} injections detected; target <= 3 s at {args.speed_rpm:g} rpm)',
        f'back to healthy after removal   {", ".join(f"{d:.2f}" for d in rec) or "none"} s',
        f'false alarms (healthy spans)    {f["false_alarms"]}; unclear verdicts {f["unclear_verdicts"]}',
        f'twin numerics                   {f.get("twin_numerics", "n/a")}; nodes exited with '
        f'{f["node_exit_codes"]}; twin nice {f["twin_nice"]}; load average (1/5/15 min) at the end '
        f'{" ".join(f"{x:.2f}" for x in f["load_average_1_5_15"])} on {os.cpu_count()} CPUs',
    ]
    print('\n'.join(lines), flush=True)


def _floor(p, twin_p99):
    if not p:
        return 'n/a (the paced-loop probe gave no figures)'
    ratio = '' if twin_p99 is None else f'; twin p99 / loop p99 = {twin_p99 / max(p["lag_p99_ms"], 1e-3):.2f}'
    return (f'a bare Python loop paced to the same deadlines beside the nodes: wake-up lag p50 / p99 / max '
            f'{p["lag_p50_ms"]:.1f} / {p["lag_p99_ms"]:.1f} / {p["lag_max_ms"]:.1f} ms, {p["late"]} of '
            f'{p["ticks"]} later than a chunk{ratio}')
