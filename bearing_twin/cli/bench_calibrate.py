"""`bearing-twin bench-calibrate [RECORDING ...]`: one calibration timed with 1 and N worker processes."""
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

HELP = 'benchmark calibrate: wall and CPU seconds with 1 and 2 worker processes, written files compared'

SYNTHETIC_S = 4.0
# the built-in pair: the twin's CWRU drive-end bearing at 12 kHz seen through one housing mode, with a
# machine background (a healthy and an outer-race record of the same "machine")
SYNTHETIC = ['--scenario', 'cwru_6205', '--set', 'simulation.sample_rate_hz=12000',
             '--set', 'simulation.bearing_substeps=16', '--set', 'operating.speed_setpoint_rpm=1796',
             '--set', 'sensor.unbalance_m_s2=0', '--set', 'sensor.electrical_m_s2=0',
             '--set', 'background={shaft_lines_m_s2: [0.2, 0.05], band_centres_hz: [200, 1000, 3000], '
                      'band_rms_m_s2: [0.05, 0.2, 0.1]}',
             '--set', 'path={direct_gain: 1.0, modes: [{frequency_hz: 3000, damping_ratio: 0.05, gain: 30}]}',
             '--seed', '5']


def add_arguments(p):
    p.add_argument('recordings', nargs='*', metavar='RECORDING',
                   help='records to calibrate on, as for calibrate (default: a built-in pair of twin '
                        f'records, healthy and outer race, {SYNTHETIC_S:g} s at 12 kHz)')
    p.add_argument('--bearing', default='6205', help='bearing designation (default 6205)')
    p.add_argument('--jobs', default='1,2', help='worker process counts to time (default 1,2)')
    p.add_argument('--json', action='store_true', help='print the figures as one JSON object')


def _synthetic_pair(tmp):
    from bearing_twin.errors import UserError
    out = []
    for name, extra in (('healthy', ['--set', 'faults=[]']), ('outer_race', [])):
        path = tmp / f'{name}.npz'
        r = subprocess.run([sys.executable, '-m', 'bearing_twin', 'simulate', *SYNTHETIC, *extra,
                            '--duration', str(SYNTHETIC_S), '--out', str(path)],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise UserError(f'simulate failed: {r.stderr.strip()}')
        out.append(path)
    return out


def run(args):
    from bearing_twin.calibration.config_out import write_config
    from bearing_twin.calibration.fit import calibrate
    from bearing_twin.cli.bench_dataset import _cpu_s, _machine
    from bearing_twin.cli.common import process_counts
    counts = process_counts(args.jobs, '--jobs', 64)
    figures = {'machine': _machine(), 'load_average_before': list(os.getloadavg()), 'jobs': {}}
    with tempfile.TemporaryDirectory(prefix='bench-calibrate-') as tmp:
        tmp = Path(tmp)
        records = args.recordings or _synthetic_pair(tmp)
        figures['records'] = [str(r) if args.recordings else Path(r).name for r in records]
        texts = {}
        for j in counts:
            cpu0, t0 = _cpu_s(), time.perf_counter()
            cal = calibrate(records, args.bearing, jobs=j)
            wall = time.perf_counter() - t0
            texts[j] = write_config(cal, tmp / f'jobs{j}.yaml').read_bytes()
            # CPU of this process and its joined workers
            figures['jobs'][j] = {'wall_s': round(wall, 1), 'cpu_s': round(_cpu_s() - cpu0, 1)}
            if not args.json:
                print(f'{j} worker process{"es" if j > 1 else ""}: {wall:7.1f} s wall, '
                      f'{figures["jobs"][j]["cpu_s"]:7.1f} s CPU', flush=True)
    figures['files_identical'] = len(set(texts.values())) == 1
    figures['load_average_after'] = list(os.getloadavg())
    if 1 in figures['jobs'] and len(counts) > 1:
        top = max(counts)
        ratio = figures['jobs'][1]['wall_s'] / figures['jobs'][top]['wall_s']
        figures['speedup'] = {'jobs': top, 'ratio': round(ratio, 2)}
    if args.json:
        print(json.dumps(figures))
    else:
        if 'speedup' in figures:
            print(f'speedup: {figures["speedup"]["ratio"]:.2f}x with {figures["speedup"]["jobs"]} workers')
        print('written configurations: ' + ('identical' if figures['files_identical'] else 'DIFFERENT'))
        print(f'machine: {figures["machine"]}; load average before {figures["load_average_before"][0]:.2f}, '
              f'after {figures["load_average_after"][0]:.2f}')
    return 0 if figures['files_identical'] else 1
