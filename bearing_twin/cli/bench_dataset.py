"""`bearing-twin bench-dataset`: runs per hour of a dataset sweep with 1 and 2 local workers and on Dask."""
import filecmp
import json
import os
from pathlib import Path
import platform
import resource
import tempfile
import time

HELP = 'benchmark dataset generation: runs/hour with 1 and 2 workers, and the overhead of the Dask path'


def add_arguments(p):
    p.add_argument('--runs', type=int, default=200, help='runs in the sweep (default 200)')
    p.add_argument('--duration', default='2.0', help='simulated seconds per run (default 2)')
    p.add_argument('--workers', default='1,2', help='local worker counts to time (default 1,2)')
    p.add_argument('--no-dask', action='store_true', help='skip the dask.distributed LocalCluster timing')
    p.add_argument('--json', action='store_true', help='print the figures as one JSON object')


def _machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as f:
            names = [line.split(':', 1)[1].strip() for line in f if line.startswith('model name')]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    return f'{cpu}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}'


def run(args):
    from bearing_twin.cli.common import positive_duration, process_counts
    from bearing_twin.dataset.runner import run_sweep
    from bearing_twin.dataset.spec import parse_spec
    from bearing_twin.errors import UserError
    from bearing_twin.resources import config_dir, load_yaml
    if not 1 <= args.runs <= 100000:
        raise UserError(f'--runs {args.runs}: must be in [1, 100000]')
    duration = positive_duration(args.duration)
    counts = process_counts(args.workers, '--workers', 256)
    raw = load_yaml(config_dir() / 'datasets' / 'bench.yaml')
    raw.update(repeats=args.runs, duration_s=duration)
    spec = parse_spec(raw, where='bench.yaml')
    figures = {'machine': _machine(), 'runs': args.runs, 'duration_s': duration,
               'load_average_before': list(os.getloadavg()), 'local': {}, 'dask': None}
    with tempfile.TemporaryDirectory(prefix='bench-dataset-') as tmp:
        for w in counts:
            cpu0 = _cpu_s()
            res = run_sweep(spec, Path(tmp) / f'local{w}', workers=w)
            figures['local'][w] = _figure(res)
            # CPU seconds of this process and its (joined) workers: a per-run cost that a busy machine
            # does not distort the way it distorts wall time
            figures['local'][w]['cpu_s_per_run'] = round((_cpu_s() - cpu0) / max(res.simulated, 1), 4)
            _report(args, f'local, {w} worker{"s" if w > 1 else ""}', figures['local'][w])
        if not args.no_dask:
            figures['dask'] = _dask(spec, Path(tmp), max(counts), figures['local'].get(max(counts)), args)
    figures['load_average_after'] = list(os.getloadavg())
    if 1 in figures['local'] and len(figures['local']) > 1:
        top = max(figures['local'])
        local = figures['local']
        figures['scaling'] = {'workers': top, 'speedup': local[1]['wall_s'] / local[top]['wall_s']}
    if args.json:
        print(json.dumps(figures))
    else:
        if 'scaling' in figures:
            scaling = figures['scaling']
            print(f'scaling: {scaling["speedup"]:.2f}x with {scaling["workers"]} workers')
        print(f'machine: {figures["machine"]}; load average before {figures["load_average_before"][0]:.2f}, '
              f'after {figures["load_average_after"][0]:.2f}')
    return 0


def _cpu_s():
    self_, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return self_.ru_utime + self_.ru_stime + children.ru_utime + children.ru_stime


def _figure(res):
    return {'wall_s': round(res.wall_s, 3), 'runs_per_hour': round(res.simulated / res.wall_s * 3600, 1),
            'failed': len(res.failed)}


def _report(args, what, fig, extra=''):
    if 'cpu_s_per_run' in fig:
        extra = f'  ({fig["cpu_s_per_run"]:.3f} CPU s per run)' + extra
    if not args.json:
        print(f'{what:28s} {fig["wall_s"]:8.1f} s  {fig["runs_per_hour"]:9.0f} runs/hour{extra}')


def _dask(spec, tmp, workers, local_fig, args):
    """The same sweep on a LocalCluster of `workers` single-threaded worker processes."""
    from distributed import Client, LocalCluster
    from bearing_twin.dataset.runner import run_sweep
    t0 = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster, set_as_default=False) as client:
        start_s = time.perf_counter() - t0
        res = run_sweep(spec, tmp / 'dask', client=client)
    fig = _figure(res)
    fig['workers'] = workers
    fig['cluster_start_s'] = round(start_s, 3)
    local = tmp / f'local{workers}'
    extra = f'  (cluster start {start_s:.1f} s not included'
    if local_fig is not None:
        fig['identical_to_local'] = all(filecmp.cmp(f, tmp / 'dask' / f.relative_to(local), shallow=False)
                                        for f in sorted(local.rglob('*.parquet')))
        fig['overhead_vs_local'] = round(fig['wall_s'] / local_fig['wall_s'] - 1, 4)
        extra += (f'; overhead vs local {100 * fig["overhead_vs_local"]:+.1f} %; files identical: '
                  f'{fig["identical_to_local"]}')
    _report(args, f'dask LocalCluster, {workers} worker{"s" if workers > 1 else ""}', fig, extra + ')')
    return fig
