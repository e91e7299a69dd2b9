"""`bearing-twin dataset SPEC --out DIR`: a labelled sweep of twin runs (local processes or Dask)."""
import sys
import time

HELP = 'generate a labelled synthetic dataset from a sweep spec (Parquet manifest + signals)'


def add_arguments(p):
    p.add_argument('spec', metavar='SPEC', help='dataset spec (.yaml) or a built-in spec name')
    p.add_argument('--out', required=True, metavar='DIR', help='output folder (created; rerun to resume)')
    where = p.add_mutually_exclusive_group()
    where.add_argument('--workers', type=int, default=None,
                       help='local worker processes (default: one per core)')
    where.add_argument('--scheduler', default=None, metavar='ADDRESS',
                       help='dask.distributed scheduler, e.g. tcp://10.0.0.5:8786: run there instead')
    p.add_argument('--only', default=None, metavar='RUNS',
                   help='simulate only these run indices, e.g. 7 or 0,4-6 (regenerate single runs)')
    p.add_argument('--dry-run', action='store_true', help='check the spec and list the sweep, run nothing')


def run(args):
    from bearing_twin.dataset.runner import connect, default_workers, run_sweep
    from bearing_twin.dataset.spec import load_spec, select
    from bearing_twin.errors import UserError
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise UserError(f'--workers {args.workers}: must be in [1, 256]')
    spec = load_spec(args.spec)
    runs = select(spec, args.only) if args.only else spec.runs
    print(describe(spec, runs))
    if args.dry_run:
        return 0
    client = connect(args.scheduler) if args.scheduler else None
    where = (f'dask scheduler {args.scheduler}' if client else
             f'{args.workers or default_workers()} local workers')
    print(f'running on {where}; writing {args.out}')
    bar = RunProgress(len(runs))
    try:
        res = run_sweep(spec, args.out, runs, workers=args.workers, client=client,
                        on_result=lambda run, ok: bar.update())
    finally:
        bar.close()
        if client is not None:
            client.close()
    rate = res.simulated / res.wall_s * 3600 if res.simulated else 0.0
    print(f'simulated {res.simulated} runs in {res.wall_s:.1f} s ({rate:.0f} runs/hour), '
          f'{res.skipped} already complete, {len(res.failed)} failed')
    print(f'manifest: {args.out}/manifest.parquet ({res.complete} of {res.total} runs complete)')
    for index, reason in res.failed[:10]:
        print(f'bearing-twin dataset: run {index} failed: {reason}', file=sys.stderr)
    return 1 if res.failed else 0


def describe(spec, runs):
    r = spec.resolved
    seg = r['segments']
    seconds = sum(run['duration_s'] for run in runs)
    segs = sum(len(run['segment_bounds']) for run in runs)
    axes = ', '.join(f'{k} ({len(v)})' if isinstance(v, list) else f'{k} (random)'
                     for k, v in r['axes'].items()) or 'none'
    return (f'spec {r["fingerprint"][:12]}: {len(spec.runs)} runs (axes: {axes}; repeats {r["repeats"]}); '
            f'selected {len(runs)} runs, {seconds:g} simulated s, {segs} segments '
            f'(length {seg["length_s"] or "whole run"}, hop {seg["hop_s"] or "length"}, '
            f'skip {seg["skip_s"]:g} s)')


class RunProgress:
    """A tqdm bar on a terminal; otherwise a line with the ETA about every 10 % (logs, CI)."""

    def __init__(self, total):
        from tqdm import tqdm
        self.total, self.done, self.t0 = total, 0, time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.bar = tqdm(total=total, unit='run', desc='dataset', disable=not self.tty)
        self.step = max(1, total // 10)

    def update(self):
        self.done += 1
        self.bar.update(1)
        if not self.tty and (self.done % self.step == 0 or self.done == self.total):
            el = time.perf_counter() - self.t0
            eta = el / self.done * (self.total - self.done)
            print(f'dataset: {self.done}/{self.total} runs, {el:.0f} s elapsed, ETA {eta:.0f} s',
                  file=sys.stderr, flush=True)

    def close(self):
        self.bar.close()
