"""Execute a sweep's runs: local worker processes or a dask.distributed cluster, then the manifest.

Both paths call simulate.simulate_run on the run dict and hand the file's bytes back to this process,
which alone writes the output folder; the files are therefore the same whichever path produced them.
At most a few runs per worker are in flight, so memory does not grow with the size of the sweep.
"""
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
import multiprocessing
import os
import signal
import socket
import time

from bearing_twin import __version__
from bearing_twin.dataset import store
from bearing_twin.dataset.simulate import simulate_run
from bearing_twin.errors import UserError

IN_FLIGHT_PER_WORKER = 2


@dataclass
class SweepResult:
    selected: int = 0
    skipped: int = 0
    simulated: int = 0
    failed: list = field(default_factory=list)     # (run index, reason)
    complete: int = 0                              # runs of the whole spec complete on disk
    total: int = 0
    wall_s: float = 0.0


def default_workers():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def probe_worker():
    """Run on a cluster worker: proves that it imports this package and says which version."""
    from bearing_twin.dataset import simulate  # noqa: F401  (the import is the check)
    return __version__


def connect(address, timeout_s=10.0):
    """A dask.distributed Client to ADDRESS with at least one worker running this version, or UserError."""
    from distributed import Client
    _check_reachable(address, timeout_s)
    try:
        client = Client(address, timeout=f'{timeout_s}s', set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise UserError(f'--scheduler {address}: cannot reach a dask scheduler there '
                        f'({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else "no reply"})'
                        ) from None
    try:
        client.wait_for_workers(1, timeout=timeout_s)
        version = client.submit(probe_worker, pure=False).result(timeout=timeout_s)
    except TimeoutError:
        client.close()
        raise UserError(f'--scheduler {address}: no worker answered within {timeout_s:g} s') from None
    except Exception as exc:  # a worker that cannot unpickle the probe lacks the package
        client.close()
        raise UserError(f'--scheduler {address}: workers cannot run bearing_twin '
                        f'({type(exc).__name__}: {exc}); install it on every worker') from None
    if version != __version__:
        client.close()
        raise UserError(f'--scheduler {address}: workers run bearing_twin {version}, this is {__version__}')
    return client


def _check_reachable(address, timeout_s):
    """Refuse a malformed address or a closed port in well under a second, before dask retries for long."""
    from distributed.comm.addressing import parse_address, parse_host_port
    try:
        scheme, loc = parse_address(address if '://' in address else f'tcp://{address}')
        if scheme not in ('tcp', 'tls'):
            return                       # inproc:// and others: leave it to dask
        host, port = parse_host_port(loc)
    except (ValueError, TypeError) as exc:
        raise UserError(f'--scheduler {address}: not a scheduler address such as tcp://HOST:8786 '
                        f'({exc})') from None
    try:
        socket.create_connection((host, port), timeout=timeout_s).close()
    except OSError as exc:
        raise UserError(f'--scheduler {address}: cannot reach a dask scheduler there '
                        f'({exc.strerror or type(exc).__name__})') from None


def run_sweep(spec, out_dir, runs=None, workers=None, client=None, on_result=None):
    """Simulate the runs of ``spec`` (default: all) not yet complete in out_dir; rebuild the manifest.

    ``client``: a dask.distributed Client (from connect) or None for local processes; ``on_result``:
    called with (run, ok) after each run.
    """
    t0 = time.perf_counter()
    runs = spec.runs if runs is None else runs
    store.prepare(out_dir, spec)
    todo = [r for r in runs if not store.is_complete(out_dir, r)]
    res = SweepResult(selected=len(runs), skipped=len(runs) - len(todo), total=len(spec.runs))
    results = None
    try:
        if todo:
            results = _dask_results(todo, client) if client is not None else \
                _local_results(todo, workers or default_workers())
            for run, payload, error in results:
                if error is None:
                    store.write_run(out_dir, run, payload[0])
                    res.simulated += 1
                else:
                    res.failed.append((run['index'], f'{type(error).__name__}: {error}'))
                if on_result is not None:
                    on_result(run, error is None)
    finally:
        if results is not None:
            results.close()     # on Ctrl-C too: queued runs are cancelled, running ones finish
        res.complete = store.write_manifest(out_dir, spec.runs)
        res.wall_s = time.perf_counter() - t0
    return res


def _local_results(todo, workers):
    # spawn: the parent may hold threads (progress bar, dask) that fork would copy in a bad state
    ex = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context('spawn'),
                             initializer=_ignore_sigint)
    pending, queue = {}, iter(todo)
    try:
        while True:
            while len(pending) < IN_FLIGHT_PER_WORKER * workers:
                run = next(queue, None)
                if run is None:
                    break
                pending[ex.submit(simulate_run, run)] = run
            if not pending:
                return
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in sorted(done, key=lambda f: pending[f]['index']):
                run = pending.pop(fut)
                try:
                    yield run, fut.result(), None
                except Exception as exc:
                    yield run, None, exc
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def _ignore_sigint():
    # Ctrl-C reaches the whole process group: the parent stops the sweep, workers finish their run quietly
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _dask_results(todo, client):
    from distributed import as_completed
    window = IN_FLIGHT_PER_WORKER * max(1, sum(client.nthreads().values()))
    pending, queue = {}, iter(todo)
    ac = as_completed(loop=client.loop)

    def submit_next():
        run = next(queue, None)
        if run is not None:
            fut = client.submit(simulate_run, run, key=f'bearing-twin-{run["run_id"]}-{run["key"][:16]}')
            pending[fut] = run
            ac.add(fut)

    try:
        for _ in range(window):
            submit_next()
        for fut in ac:
            run = pending.pop(fut)
            try:
                result = fut.result()
            except Exception as exc:
                result, error = None, exc
            else:
                error = None
            fut.release()
            submit_next()
            yield run, result, error
    finally:
        if pending:
            client.cancel(list(pending))
