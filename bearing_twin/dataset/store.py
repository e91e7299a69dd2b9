"""The output folder: spec.yaml, signals/<run_id>.parquet (one per run), manifest.parquet.

Every file appears by os.replace of a finished temporary file, so a run's signal file exists only when
it is complete; it carries its manifest rows and its run key in the Parquet metadata. Resuming is
therefore: keep each signal file whose key matches its run, redo the others, rebuild the manifest.
"""
import io
import json
import os
import re
from pathlib import Path
import uuid

import pyarrow as pa
import pyarrow.parquet as pq
import yaml

from bearing_twin.dataset.simulate import META_KEY
from bearing_twin.errors import UserError

SPEC_FILE = 'spec.yaml'
MANIFEST_FILE = 'manifest.parquet'
SIGNALS_DIR = 'signals'
TMP_MARK = '.tmp-'


def atomic_write(path, data: bytes):
    path = Path(path)
    tmp = path.with_name(f'.{path.name}{TMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}')
    try:
        with open(tmp, 'wb') as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def signal_path(out_dir, run):
    return Path(out_dir) / SIGNALS_DIR / f'{run["run_id"]}.parquet'


def prepare(out_dir, spec):
    """Create the folder or check that it holds this spec's dataset; remove leftovers of a killed sweep."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise UserError(f'--out {out}: exists and is not a folder')
    spec_file = out / SPEC_FILE
    if spec_file.exists():
        try:
            old = yaml.safe_load(spec_file.read_text(encoding='utf-8')) or {}
        except (yaml.YAMLError, UnicodeDecodeError):
            old = {}
        if old.get('fingerprint') != spec.fingerprint:
            raise UserError(f'--out {out}: holds a dataset of another spec (fingerprint '
                            f'{str(old.get("fingerprint"))[:12]}, this spec {spec.fingerprint[:12]}); '
                            f'choose another folder')
    elif out.exists() and any(out.iterdir()):
        raise UserError(f'--out {out}: folder is not empty and holds no {SPEC_FILE}; choose an empty '
                        f'or new folder')
    if not out.parent.exists():
        raise UserError(f'--out {out}: parent folder {out.parent} does not exist')
    (out / SIGNALS_DIR).mkdir(parents=True, exist_ok=True)
    for stale in (out / SIGNALS_DIR).glob(f'.*{TMP_MARK}*'):
        stale.unlink()
    for stale in out.glob(f'.*{TMP_MARK}*'):
        stale.unlink()
    if not spec_file.exists():
        atomic_write(spec_file, yaml.safe_dump(spec.resolved, sort_keys=False, allow_unicode=True).encode())


def run_meta(path):
    """The run's metadata from its signal file, or None when the file is missing or unreadable."""
    try:
        meta = pq.read_schema(path).metadata or {}
        return json.loads(meta[META_KEY])
    except (OSError, KeyError, ValueError, pa.ArrowException):
        return None


def is_complete(out_dir, run):
    meta = run_meta(signal_path(out_dir, run))
    return meta is not None and meta.get('key') == run['key']


def write_run(out_dir, run, data):
    atomic_write(signal_path(out_dir, run), data)


def write_manifest(out_dir, runs):
    """manifest.parquet from the signal files of the complete runs, in run order; -> number of runs."""
    rows, done = [], 0
    for run in runs:
        meta = run_meta(signal_path(out_dir, run))
        if meta is None or meta.get('key') != run['key']:
            continue
        rows.extend(meta['rows'])
        done += 1
    table = rows_table(rows)
    table = table.replace_schema_metadata({b'bearing_twin.dataset': json.dumps(
        {'runs_complete': done, 'runs_total': len(runs), 'segments': len(rows)}).encode()})
    buf = io.BytesIO()
    pq.write_table(table, buf, compression='zstd')
    atomic_write(Path(out_dir) / MANIFEST_FILE, buf.getvalue())
    return done


LEADING = ('run_id', 'run_index', 'segment_index', 'label', 'fault_count', 'max_spall_length_m')
FAULT_FIELDS = ('location', 'shape', 'length_m', 'angle_rad', 'depth_m', 'angular_width_rad', 'element_index',
                'depth_scatter')
FREQUENCIES = ('shaft_hz', 'bpfo_hz', 'bpfi_hz', 'bsf_hz', 'ftf_hz', 'fault_frequency_hz')
LOCATION = ('signal_file', 'start_sample', 'stop_sample', 'start_s', 'duration_s', 'sample_rate_hz',
            'run_duration_s', 'seed', 'healthy_numerics')


def column_order(name):
    """Labels, fault slots, fault frequencies, where the signal is, then parameters by name."""
    if name in LEADING:
        return (0, LEADING.index(name), '')
    m = re.match(r'fault(\d+)_(.*)$', name)
    if m and m.group(2) in FAULT_FIELDS:
        return (1, int(m.group(1)) * 100 + FAULT_FIELDS.index(m.group(2)), '')
    if name in FREQUENCIES:
        return (2, FREQUENCIES.index(name), '')
    if name in LOCATION:
        return (3, LOCATION.index(name), '')
    return (4, 0, name)


def rows_table(rows):
    """One typed column per key (first-seen order); a column mixing types becomes text."""
    names = sorted(dict.fromkeys(k for r in rows for k in r), key=column_order)
    columns = {}
    for name in names:
        values = [r.get(name) for r in rows]
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, bool) for v in present):
            columns[name] = pa.array(values, pa.bool_())
        elif present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
            columns[name] = pa.array(values, pa.int64())
        elif present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
            columns[name] = pa.array([None if v is None else float(v) for v in values], pa.float64())
        else:
            columns[name] = pa.array([None if v is None else v if isinstance(v, str) else json.dumps(v)
                                      for v in values], pa.string())
    return pa.table(columns) if columns else pa.table({'run_id': pa.array([], pa.string())})
