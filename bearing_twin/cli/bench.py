"""`bearing-twin bench`: speed and accuracy of the twin's integrator on the default scenario."""
import os
import subprocess
import sys
import tempfile
import time

from bearing_twin.cli.common import add_config_arguments, config_from_args
from bearing_twin.model.reference import fast_run, reference_run, relative_l2, solve_ivp_run
from bearing_twin.model.twin import Twin

HELP = 'benchmark the integrator: real-time factor, JIT start-up, error, ratio against solve_ivp'

_STARTUP = ('import time; t = time.perf_counter(); '
            'from bearing_twin.model.config import load_config; from bearing_twin.model.twin import Twin; '
            'Twin(load_config("default")).advance(100); print(time.perf_counter() - t)')


def add_arguments(p):
    add_config_arguments(p)
    p.add_argument('--duration', type=float, default=5.0,
                   help='simulated seconds timed for the real-time factor')
    p.add_argument('--window', type=float, default=0.1,
                   help='simulated seconds compared against the reference and solve_ivp (default 0.1)')
    p.add_argument('--skip-ivp', action='store_true', help='leave out the (slow) solve_ivp comparison')
    p.add_argument('--ivp-max-step', type=float, default=1e-5,
                   help='max_step of the solve_ivp baseline (s; default 1e-5, as public simulators use)')
    p.add_argument('--ivp-rtol', type=float, default=1e-3,
                   help='rtol of the solve_ivp baseline (default 1e-3)')


def _startup_seconds(cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, '-c', _STARTUP], env=env, capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def run(args):
    cfg = config_from_args(args)
    fs = cfg.sample_rate_hz
    print(f'scenario: {cfg.data.get("description", "").strip()[:100]}...')
    print(f'bearing {cfg.geometry.name}, {len(cfg.faults)} fault(s), {fs:.0f} Hz output, '
          f'{cfg.bearing_substeps} bearing sub-steps ({1e6 / fs / cfg.bearing_substeps:.2f} us)')

    with tempfile.TemporaryDirectory() as cache:
        cold = _startup_seconds(cache)
        warm = _startup_seconds(cache)
    print(f'start-up to first samples (import + JIT): empty cache {cold:.2f} s, warm cache {warm:.2f} s')

    twin = Twin(cfg)
    twin.advance(int(0.05 * fs))                       # compiled already; settle
    chunk = int(0.02 * fs)
    n_chunks = max(1, int(args.duration / 0.02))
    # thread CPU time: the simulation runs on this one thread; library threads idling elsewhere in the
    # process (BLAS) would otherwise count too
    cpu0, wall0 = time.thread_time(), time.perf_counter()
    for _ in range(n_chunks):
        twin.advance(chunk)
    cpu, wall = time.thread_time() - cpu0, time.perf_counter() - wall0
    sim = n_chunks * chunk / fs
    print(f'real-time factor: {cpu / sim:.4f} CPU s per simulated s on one core ({wall / sim:.4f} wall), '
          f'{sim:.1f} s simulated in 20 ms chunks (target <= 0.2, aim <= 0.05)')

    n = int(args.window * fs)
    t0 = time.process_time()
    ref = reference_run(cfg, n, n_ref=100)
    t_ref = time.process_time() - t0
    fast = fast_run(cfg, n)
    err = relative_l2(fast['accel_y'], ref['accel_y'])
    fric = fast['torque_friction'].mean() / ref['torque_friction'].mean() - 1
    print(f'accuracy over {args.window} s against RK4 at {1e6 / fs / 100:.2f} us ({t_ref:.1f} s CPU): '
          f'outer-ring accel y relative L2 {100 * err:.3f} %, mean bearing torque {100 * fric:+.4f} %')
    if args.skip_ivp:
        return 0
    t0 = time.process_time()
    ivp = solve_ivp_run(cfg, n, method='RK45', rtol=args.ivp_rtol, atol=1e-12, max_step=args.ivp_max_step)
    t_ivp = time.process_time() - t0
    err_ivp = relative_l2(ivp['accel_y'], ref['accel_y'])
    print(f'solve_ivp: RK45, rtol {args.ivp_rtol:g}, max_step {args.ivp_max_step:g} s, '
          'numpy right-hand side, '
          f'{ivp["nfev"]} evaluations: {t_ivp:.2f} s CPU, relative L2 {100 * err_ivp:.4f} %')
    for substeps in (cfg.bearing_substeps, 8, 16, 32, 64):
        t_fast = min(_timed(fast_run, cfg, n, substeps) for _ in range(3))
        err_s = relative_l2(fast_run(cfg, n, substeps)['accel_y'], ref['accel_y'])
        if err_s <= err_ivp:
            print(f'twin integrator at {substeps} sub-steps: {t_fast:.4f} s CPU, relative L2 '
                  f'{100 * err_s:.4f} % (equal or better) -> {t_ivp / t_fast:.0f}x faster than solve_ivp '
                  f'(target >= 100x)')
            return 0
    print(f'twin integrator does not reach the error of this solve_ivp run ({100 * err_ivp:.4f} %) '
          f'with up to 64 sub-steps (best {100 * err_s:.4f} %): no ratio at equal error')
    return 0


def _timed(fn, *args):
    t0 = time.process_time()
    fn(*args)
    return time.process_time() - t0
