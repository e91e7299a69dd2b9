"""Dataset specs: axis forms, run expansion, per-run seeds, and the refusals (before anything runs)."""
import math
import subprocess
import sys

import pytest

from bearing_twin.cli.main import main
from bearing_twin.dataset.axes import derive_seed
from bearing_twin.dataset.spec import load_spec, parse_spec, select, spec_names
from bearing_twin.errors import UserError


def spec(**kw):
    raw = {'seed': 7, 'duration_s': 0.3, 'axes': {}}
    raw.update(kw)
    return parse_spec(raw)


def test_grid_expansion_order_and_values():
    s = spec(axes={'fault.location': ['outer_race', 'inner_race'],
                   'operating.speed_setpoint_rpm': {'from': 900, 'to': 1500, 'step': 300},
                   'fault.length_mm': {'from': 0.1, 'to': 1.0, 'num': 3, 'scale': 'log'}}, repeats=2)
    assert len(s) == 2 * 3 * 3 * 2
    first, last = s.runs[0], s.runs[-1]
    assert first['values'] == {'fault.location': 'outer_race', 'operating.speed_setpoint_rpm': 900,
                               'fault.length_mm': pytest.approx(0.1)}
    assert last['values']['fault.location'] == 'inner_race'
    assert last['values']['operating.speed_setpoint_rpm'] == 1500
    assert s.runs[1]['values']['fault.length_mm'] == pytest.approx(0.1)          # repeats innermost
    assert s.runs[2]['values']['fault.length_mm'] == pytest.approx(math.sqrt(0.1))  # log range midpoint
    # the run's scenario is what load_config resolved: mm and degrees at the edge, m and rad in the model
    scen = last['scenario']
    assert scen['operating']['speed_setpoint_rpm'] == 1500
    assert scen['faults'][0]['location'] == 'inner_race'
    assert scen['faults'][0]['length_mm'] == pytest.approx(1.0)


def test_seeds_derive_from_spec_seed_and_index_only():
    a = spec(axes={'fault.angle_deg': {'uniform': [0, 360]}}, repeats=5)
    b = spec(axes={'fault.angle_deg': {'uniform': [0, 360]}}, repeats=8)
    seeds = [r['seed'] for r in a.runs]
    assert len(set(seeds)) == 5
    assert seeds == [derive_seed(7, i, 'twin') for i in range(5)]
    # a longer sweep of the same spec keeps the first runs exactly: run k never depends on others
    assert [r['values'] for r in b.runs[:5]] == [r['values'] for r in a.runs]
    assert [r['seed'] for r in b.runs[:5]] == seeds
    assert all(0 <= r['values']['fault.angle_deg'] <= 360 for r in b.runs)
    c = parse_spec({'seed': 8, 'duration_s': 0.3, 'repeats': 5,
                    'axes': {'fault.angle_deg': {'uniform': [0, 360]}}})
    assert [r['seed'] for r in c.runs] != seeds
    assert a.fingerprint != c.fingerprint


def test_random_draw_forms_stay_in_their_ranges():
    s = spec(repeats=40, axes={'fault.location': {'choice': ['none', 'outer_race']},
                               'fault.length_mm': {'log_uniform': [0.1, 1.5]},
                               'simulation.bearing_substeps': {'integers': [3, 5]}})
    locs = {r['values']['fault.location'] for r in s.runs}
    assert locs == {'none', 'outer_race'}
    for r in s.runs:
        assert 0.1 <= r['values']['fault.length_mm'] <= 1.5
        assert r['values']['simulation.bearing_substeps'] in (3, 4, 5)
        assert (r['scenario']['faults'] == []) == (r['values']['fault.location'] == 'none')


def test_several_faults_and_parameter_sets():
    s = spec(axes={'faults': [[{'location': 'outer_race', 'length_mm': 0.5}]],
                   'faults.1.location': ['none', 'inner_race'],
                   'bearing': ['6203_paper', 6205],
                   'bearing.radial_clearance_m': 5e-6})
    counts = [len(r['scenario']['faults']) for r in s.runs]
    assert counts == [1, 1, 2, 2]
    assert s.runs[2]['param_sets']['bearing'] == '6203_paper'
    assert s.runs[3]['param_sets']['bearing'] == '6205'
    assert s.runs[3]['scenario']['bearing']['n_elements'] == 9
    assert s.runs[3]['scenario']['bearing']['radial_clearance_m'] == 5e-6


def test_yaml_exponent_numbers_are_numbers(tmp_path):
    # PyYAML reads 5e-4 (no sign in the exponent) as text; the spec treats it as the number it means
    p = tmp_path / 's.yaml'
    p.write_text('duration_s: 0.3\naxes:\n'
                 '  sensor.noise_density_m_s2_per_sqrt_hz: {log_uniform: [1e-4, 1e-3]}\n')
    r = load_spec(p).runs[0]
    assert 1e-4 <= r['scenario']['sensor']['noise_density_m_s2_per_sqrt_hz'] <= 1e-3


def test_segments_cut_the_run():
    s = spec(duration_s=1.0, segments={'length_s': 0.4, 'hop_s': 0.2, 'skip_s': 0.1})
    assert s.runs[0]['segment_bounds'] == [(5000, 25000), (15000, 35000), (25000, 45000)]
    whole = spec(duration_s=0.5)
    assert whole.runs[0]['segment_bounds'] == [(0, 25000)]


@pytest.mark.parametrize('raw, words', [
    ({'axes': {}, 'sweep': {}}, "unknown key 'sweep'"),
    ({'axes': {'operating.speed_rpm': [1]}}, "unknown key 'speed_rpm' of operating"),
    ({'axes': {'fault.size_mm': [1]}}, "unknown fault key 'size_mm'"),
    ({'axes': {'gearbox.ratio': [1]}}, 'unknown axis'),
    ({'axes': {'simulation.seed': [1, 2]}}, 'set the top-level seed'),
    ({'axes': {'fault.length_mm': []}}, 'sweep empty'),
    ({'axes': {'fault.length_mm': {'from': 0.1, 'to': 1, 'num': 0}}}, 'sweep empty'),
    ({'axes': {'fault.length_mm': {'from': 1, 'to': 0.1, 'step': 0.1}}}, 'the sweep is empty'),
    ({'repeats': 0}, 'sweep empty'),
    ({'axes': {'fault.length_mm': {'uniform': [2, 1]}}}, 'needs low < high'),
    ({'axes': {'fault.length_mm': {'from': 0.1}}}, 'needs both from and to'),
    ({'axes': {'fault.length_mm': [0.5, 7.0]}},
     'run 1 (fault.length_mm=7.0): fault.length_m=0.007: a spall must be shorter'),
    ({'axes': {'fault.location': ['outer_race', 'cage']}}, "run 1 (fault.location='cage')"),
    ({'axes': {'operating.speed_setpoint_rpm': [1500, 9000]}}, 'speed_setpoint_rpm=9000'),
    ({'axes': {'bearing': ['6203_paper', '9999']}}, "unknown bearings parameter set '9999'"),
    ({'segments': {'length_s': 0.5}}, 'holds no segment of 0.5 s'),
    ({'channels': ['accel_z']}, "unknown channel 'accel_z'"),
])
def test_bad_specs_are_refused_with_the_reason(raw, words):
    with pytest.raises(UserError) as exc:
        spec(**raw)
    assert words in str(exc.value)


def test_impossible_spall_names_the_limit():
    with pytest.raises(UserError) as exc:
        spec(axes={'fault.length_mm': {'log_uniform': [0.1, 8.0]}}, repeats=50)
    assert 'a spall must be shorter than the rolling element (0.00676 m)' in str(exc.value)


def test_only_selects_runs():
    s = spec(repeats=6)
    assert [r['index'] for r in select(s, '0,3-4')] == [0, 3, 4]
    with pytest.raises(UserError, match='run 6 does not exist'):
        select(s, '6')


def test_builtin_specs_are_valid():
    names = spec_names()
    assert {'detectability', 'bench', 'multi_fault', 'shapes_and_bearings'} <= set(names)
    for name in names:
        assert len(load_spec(name)) > 0


def test_cli_refuses_before_writing(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('axes:\n  fault.length_mm: [1.0, 9.0]\n')
    out = tmp_path / 'out'
    assert main(['dataset', str(bad), '--out', str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'run 1 (fault.length_mm=9.0)' in err[0]
    assert not out.exists()


@pytest.mark.slow
def test_unreachable_scheduler_is_refused_in_one_line(tmp_path):
    good = tmp_path / 'good.yaml'
    good.write_text('duration_s: 0.3\n')
    out = tmp_path / 'out'
    p = subprocess.run([sys.executable, '-m', 'bearing_twin.cli.main', 'dataset', str(good),
                        '--out', str(out), '--scheduler', 'tcp://127.0.0.1:9'],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [
        'bearing-twin dataset: error: --scheduler tcp://127.0.0.1:9: cannot reach a dask scheduler there '
        '(Connection refused)']
    assert not out.exists()
