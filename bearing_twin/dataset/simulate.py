"""What a worker does with one run: simulate it, cut it into segments, return the file's bytes.

A pure function of the run dict (which carries its seed): the local pool and a dask.distributed worker
call the same function, and the bytes do not depend on where it ran. The worker writes nothing; the
process that owns the output folder writes the file (no shared file system needed on a cluster).
"""
import io
import json
import math

import pyarrow as pa
import pyarrow.parquet as pq

from bearing_twin.model.bearing_geometry import fault_frequencies
from bearing_twin.model.config import load_config
from bearing_twin.model.twin import Twin

META_KEY = b'bearing_twin.run'
PARAM_SECTIONS = ('motor', 'bearing', 'structure', 'sensor', 'operating', 'simulation')
# whole-number parameters; every other number is written as a float, whatever the YAML wrote
INTEGER_PARAMS = {'motor.pole_pairs', 'bearing.n_elements', 'simulation.bearing_substeps', 'simulation.seed'}


def simulate_run(run):
    """-> (parquet_bytes, manifest_rows) for one run dict from spec.make_run."""
    cfg = load_config(data=run['scenario'])
    twin = Twin(cfg)
    fs = twin.sample_rate_hz
    n_total = int(round(run['duration_s'] * fs))
    out = twin.advance(n_total)         # one call: chunking would not change the numbers
    rows = segment_rows(run, cfg, twin, out)
    columns = {c: out[c] if run['dtype'] == 'float64' else out[c].astype(run['dtype'])
               for c in run['channels']}
    meta = {'format': 'bearing-twin-run/1', 'run_id': run['run_id'], 'run_index': run['index'],
            'key': run['key'], 'seed': run['seed'], 'sample_rate_hz': fs, 'values': run['values'],
            'scenario': twin.config, 'healthy_numerics': bool(twin.healthy_numerics),
            'numerical_resets': int(twin.numerical_resets), 'rows': rows}
    table = pa.table({c: pa.array(v) for c, v in columns.items()})
    table = table.replace_schema_metadata({META_KEY: json.dumps(meta).encode()})
    buf = io.BytesIO()
    pq.write_table(table, buf, compression='zstd', use_dictionary=False, write_statistics=False)
    return buf.getvalue(), rows


def fault_label(faults):
    """'healthy', the one fault location present, or the locations joined by '+' (mixed faults)."""
    locations = sorted({f.location for f in faults})
    return '+'.join(locations) if locations else 'healthy'


def segment_rows(run, cfg, twin, out):
    geometry, faults, fs = cfg.geometry, cfg.faults, twin.sample_rate_hz
    label = fault_label(faults)
    common = {'run_id': run['run_id'], 'run_index': run['index'], 'seed': run['seed'], 'label': label,
              'fault_count': len(faults),
              'max_spall_length_m': max((f.length_m for f in faults), default=0.0)}
    for i, f in enumerate(faults):
        common.update({f'fault{i}_location': f.location, f'fault{i}_shape': f.shape,
                       f'fault{i}_length_m': f.length_m, f'fault{i}_angle_rad': f.angle_rad,
                       f'fault{i}_depth_m': f.depth(geometry),
                       f'fault{i}_angular_width_rad': f.angular_width(geometry),
                       f'fault{i}_element_index': f.element_index,
                       f'fault{i}_depth_scatter': f.depth_scatter})
    for kind, name in run['param_sets'].items():
        common[f'{kind}.set'] = name
    for section in PARAM_SECTIONS:
        for k, v in twin.config[section].items():
            if k not in ('set', 'description', 'source'):
                name = f'{section}.{k}'
                common[name] = v if name in INTEGER_PARAMS or not isinstance(v, int) or isinstance(v, bool) \
                    else float(v)
    for k, v in run['values'].items():
        if isinstance(v, (list, dict)):
            common[f'axis.{k}'] = json.dumps(v, sort_keys=True)
    common.update({'sample_rate_hz': fs, 'run_duration_s': run['duration_s'],
                   'healthy_numerics': bool(twin.healthy_numerics)})
    rows = []
    for j, (a, b) in enumerate(run['segment_bounds']):
        shaft_hz = float(out['speed'][a:b].mean()) / (2 * math.pi)
        ff = fault_frequencies(geometry, shaft_hz)
        row = dict(common)
        row.update({'segment_index': j, 'start_sample': a, 'stop_sample': b, 'start_s': a / fs,
                    'duration_s': (b - a) / fs, 'shaft_hz': shaft_hz,
                    'bpfo_hz': ff['bpfo'], 'bpfi_hz': ff['bpfi'], 'bsf_hz': ff['bsf'], 'ftf_hz': ff['ftf'],
                    'fault_frequency_hz': characteristic_hz(label, ff),
                    'signal_file': f'signals/{run["run_id"]}.parquet'})
        rows.append(row)
    return rows


def characteristic_hz(label, ff):
    """The line the label's fault puts into the envelope spectrum (BPFO, BPFI, 2 BSF); None otherwise."""
    if label == 'outer_race':
        return ff['bpfo']
    if label == 'inner_race':
        return ff['bpfi']
    if label == 'rolling_element':
        return 2 * ff['bsf']
    return None
