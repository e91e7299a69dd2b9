"""Dataset sweeps end to end: manifest labels, single-run reproducibility, resume, local == LocalCluster."""
import filecmp
import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pyarrow.parquet as pq
import pytest

from bearing_twin.cli.main import main
from bearing_twin.dataset.runner import run_sweep
from bearing_twin.dataset.spec import load_spec
from bearing_twin.model.bearing_geometry import fault_frequencies
from bearing_twin.model.config import load_config
from bearing_twin.model.twin import Twin

SPEC = """\
description: test sweep
seed: 99
duration_s: 0.3
segments: {length_s: 0.1, hop_s: 0.1, skip_s: 0.05}
channels: [accel_y, speed]
axes:
  fault.location: [none, outer_race, inner_race, rolling_element]
  fault.length_mm: {log_uniform: [0.2, 1.2]}
  fault.angle_deg: {uniform: [0, 360]}
  operating.speed_setpoint_rpm: {choice: [1200, 1800]}
  sensor.noise_density_m_s2_per_sqrt_hz: [1.0e-3]
"""


pytestmark = pytest.mark.slow          # dataset sweeps of several twin runs

@pytest.fixture(scope='module')
def reference(tmp_path_factory):
    """A 4-run dataset made with 2 local worker processes."""
    d = tmp_path_factory.mktemp('ds')
    (d / 'spec.yaml').write_text(SPEC)
    spec = load_spec(d / 'spec.yaml')
    res = run_sweep(spec, d / 'local', workers=2)
    assert res.failed == [] and res.simulated == 4 and res.complete == 4
    return spec, d / 'local'


def files(root):
    return sorted(p.relative_to(root) for p in root.rglob('*') if p.is_file())


def same_tree(a, b):
    fa, fb = files(a), files(b)
    assert fa == fb
    return [f for f in fa if not filecmp.cmp(a / f, b / f, shallow=False)]


def test_layout_and_manifest_labels_match_the_configuration(reference):
    spec, d = reference
    assert files(d) == sorted(map(type(files(d)[0]), ['manifest.parquet', 'spec.yaml'] +
                                  [f'signals/run_{i:06d}.parquet' for i in range(4)]))
    rows = pq.read_table(d / 'manifest.parquet').to_pylist()
    assert len(rows) == 4 * 2              # (0.3 - 0.05) s holds two 0.1 s segments
    for row in rows:
        run = spec.runs[row['run_index']]
        v = run['values']
        loc = v['fault.location']
        assert row['label'] == ('healthy' if loc == 'none' else loc)
        assert row['fault_count'] == (0 if loc == 'none' else 1)
        if loc != 'none':
            assert row['fault0_location'] == loc
            assert row['fault0_length_m'] == pytest.approx(v['fault.length_mm'] * 1e-3, rel=1e-12)
            assert row['fault0_angle_rad'] == pytest.approx(math.radians(v['fault.angle_deg']), rel=1e-12)
            assert row['fault0_shape'] == 'parabolic'
        assert row['operating.speed_setpoint_rpm'] == v['operating.speed_setpoint_rpm']
        assert row['sensor.noise_density_m_s2_per_sqrt_hz'] == 1e-3
        assert row['seed'] == run['seed'] == row['simulation.seed']
        # the shaft turns a little slower than the set-point (slip), and the fault frequencies follow it
        slip = 1 - row['shaft_hz'] * 60 / v['operating.speed_setpoint_rpm']
        assert 0 <= slip < 0.03
        cfg = load_config(data=run['scenario'])
        ff = fault_frequencies(cfg.geometry, row['shaft_hz'])
        assert row['bpfo_hz'] == ff['bpfo'] and row['bpfi_hz'] == ff['bpfi']
        assert row['bsf_hz'] == ff['bsf'] and row['ftf_hz'] == ff['ftf']
        expect = {'outer_race': ff['bpfo'], 'inner_race': ff['bpfi'],
                  'rolling_element': 2 * ff['bsf']}.get(loc)
        assert row['fault_frequency_hz'] == expect
        assert row['start_sample'] == 2500 + 5000 * row['segment_index']
        assert row['stop_sample'] - row['start_sample'] == 5000
        assert row['signal_file'] == f'signals/{run["run_id"]}.parquet'


def test_a_single_run_regenerates_alone_with_the_same_numbers(reference, tmp_path, capsys):
    spec, d = reference
    spec_file = d.parent / 'spec.yaml'
    assert main(['dataset', str(spec_file), '--out', str(tmp_path / 'one'), '--only', '2']) == 0
    capsys.readouterr()
    assert filecmp.cmp(d / 'signals/run_000002.parquet', tmp_path / 'one/signals/run_000002.parquet',
                       shallow=False)
    assert len(list((tmp_path / 'one/signals').iterdir())) == 1
    # and without the dataset code: the scenario stored in the file rebuilds the twin exactly
    table = pq.read_table(d / 'signals/run_000002.parquet')
    meta = json.loads(table.schema.metadata[b'bearing_twin.run'])
    twin = Twin(load_config(data=meta['scenario']))
    out = twin.advance(int(round(0.3 * twin.sample_rate_hz)))
    np.testing.assert_array_equal(table.column('accel_y').to_numpy(), out['accel_y'])
    np.testing.assert_array_equal(table.column('speed').to_numpy(), out['speed'])


def test_local_cluster_gives_identical_files(reference, tmp_path):
    from distributed import LocalCluster
    spec, d = reference
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol='tcp', host='127.0.0.1',
                      dashboard_address=None) as cluster:
        rc = main(['dataset', str(d.parent / 'spec.yaml'), '--out', str(tmp_path / 'dask'),
                   '--scheduler', cluster.scheduler_address])
    assert rc == 0
    assert same_tree(d, tmp_path / 'dask') == []


def test_resume_after_a_killed_sweep(reference, tmp_path, capsys):
    spec, d = reference
    out = tmp_path / 'resumed'
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    p = subprocess.Popen([sys.executable, '-m', 'bearing_twin.cli.main', 'dataset',
                          str(d.parent / 'spec.yaml'), '--out', str(out), '--workers', '1'],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                         start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and p.poll() is None:
            signals = out / 'signals'
            if signals.is_dir() and any(f.suffix == '.parquet' for f in signals.iterdir()):
                break
            time.sleep(0.005)
        os.killpg(p.pid, signal.SIGKILL)          # power cut: no clean-up of any kind
    finally:
        p.wait(timeout=30)
    done = sorted((out / 'signals').glob('run_*.parquet'))
    assert 1 <= len(done) < 4, 'the sweep finished before it could be interrupted'
    assert not (out / 'manifest.parquet').exists()
    kept = {f.name: f.stat().st_mtime_ns for f in done if f.name != 'run_000003.parquet'}
    # what a crash can leave: a temporary file; and a damaged signal file in place of a finished one
    (out / 'signals/.run_000003.parquet.tmp-1-deadbeef').write_bytes(b'partial')
    (out / 'signals/run_000003.parquet').write_bytes(b'not parquet')
    assert main(['dataset', str(d.parent / 'spec.yaml'), '--out', str(out), '--workers', '1']) == 0
    text = capsys.readouterr().out
    assert f'{len(done)} already complete' in text
    assert {n: (out / 'signals' / n).stat().st_mtime_ns for n in kept} == kept   # not redone
    assert same_tree(d, out) == []
    # a third call has nothing left to do
    assert main(['dataset', str(d.parent / 'spec.yaml'), '--out', str(out)]) == 0
    assert 'simulated 0 runs' in capsys.readouterr().out


def test_another_spec_into_the_same_folder_is_refused(reference, tmp_path, capsys):
    spec, d = reference
    other = tmp_path / 'other.yaml'
    other.write_text(SPEC.replace('seed: 99', 'seed: 100'))
    assert main(['dataset', str(other), '--out', str(d)]) == 2
    assert 'holds a dataset of another spec' in capsys.readouterr().err
