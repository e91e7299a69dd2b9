"""The integrator: convergence with step size, agreement with reference solutions, chunking invariance,
determinism, recovery from a numerical failure."""
import numpy as np
import pytest

from bearing_twin.model.config import load_config
from bearing_twin.model.reference import fast_run, reference_run, relative_l2, solve_ivp_run
from bearing_twin.model.twin import Twin

N_02S = 10000      # 0.2 s at 50 kHz


@pytest.fixture(scope='module')
def cfg():
    return load_config('default')


@pytest.fixture(scope='module')
def reference(cfg):
    return reference_run(cfg, N_02S, n_ref=100)       # RK4, 0.2 us


def test_halving_the_step_changes_acceleration_by_less_than_one_percent(cfg):
    coarse = fast_run(cfg, N_02S)
    fine = fast_run(cfg, N_02S, substeps=2 * cfg.bearing_substeps)
    assert relative_l2(coarse['accel_y'], fine['accel_y']) < 0.01


@pytest.mark.slow
def test_fast_integrator_agrees_with_small_step_reference(cfg, reference):
    fast = fast_run(cfg, N_02S)
    assert relative_l2(fast['accel_y'], reference['accel_y']) < 0.01
    assert relative_l2(fast['accel_x'], reference['accel_x']) < 0.01
    fric_fast, fric_ref = fast['torque_friction'].mean(), reference['torque_friction'].mean()
    assert abs(fric_fast / fric_ref - 1) < 0.01


@pytest.mark.slow
def test_error_falls_at_second_order(cfg, reference):
    """ETD2RK is second order: a quarter of the step gives about 1/16 of the error."""
    e1 = relative_l2(fast_run(cfg, N_02S, substeps=2)['accel_y'], reference['accel_y'])
    e4 = relative_l2(fast_run(cfg, N_02S, substeps=8)['accel_y'], reference['accel_y'])
    assert e4 < e1 / 8


@pytest.mark.slow
def test_reference_itself_converged(cfg, reference):
    finer = reference_run(cfg, 2000, n_ref=200)
    assert relative_l2(reference['accel_y'][:2000], finer['accel_y']) < 1e-4


@pytest.mark.slow
@pytest.mark.timeout(300)     # 54 s here under load; the 120 s default would cut it on a busier machine
def test_independent_numpy_model_agrees(cfg, reference):
    """solve_ivp on a separate numpy implementation of the same equations (20 ms, tight tolerances)."""
    ivp = solve_ivp_run(cfg, 1000, method='DOP853', rtol=1e-8, atol=1e-13, max_step=2e-6)
    assert ivp['success']
    assert relative_l2(ivp['accel_y'], reference['accel_y'][:1000]) < 0.01
    assert np.allclose(ivp['speed'], reference['speed'][:1000], rtol=1e-6)


@pytest.mark.parametrize('shape', ['rectangular', 'triangular'])
def test_other_shapes_converge_too(shape):
    cfg = load_config('default', overrides=[f'faults=[{{shape: {shape}, length_mm: 1.0, angle_deg: 270}}]'])
    a = fast_run(cfg, N_02S, substeps=8)['accel_y']
    b = fast_run(cfg, N_02S, substeps=16)['accel_y']
    assert relative_l2(a, b) < 0.02


def test_fifty_chunks_equal_one_run_bit_for_bit(cfg):
    whole = Twin(cfg).advance(50000)
    twin = Twin(cfg)
    parts = [twin.advance(1000) for _ in range(50)]
    for key in whole:
        assert np.array_equal(whole[key], np.concatenate([p[key] for p in parts])), key


def test_uneven_chunks_equal_too(cfg):
    whole = Twin(cfg).advance(7919)
    twin = Twin(cfg)
    sizes = [1, 2, 997, 13, 4000, 2906]
    parts = [twin.advance(n) for n in sizes]
    assert np.array_equal(whole['accel_y'], np.concatenate([p['accel_y'] for p in parts]))


def test_same_seed_same_output_other_seed_other_noise(cfg):
    a = Twin(cfg).advance(5000)
    b = Twin(cfg).advance(5000)
    c = Twin(cfg, seed=cfg.seed + 1).advance(5000)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a['accel_y'], c['accel_y'])
    assert np.isclose(a['speed'].mean(), c['speed'].mean(), rtol=1e-4)


def test_runtime_changes_take_effect_at_next_chunk(cfg):
    twin = Twin(cfg)
    twin.advance(1000)
    twin.set_faults([])
    healthy = twin.advance(25000)['accel_raw_y'][5000:]
    ref = Twin(cfg).advance(26000)['accel_raw_y'][6000:]
    assert np.abs(healthy).max() < 0.1 * np.abs(ref).max()


def test_nan_state_is_recovered(cfg):
    twin = Twin(cfg)
    twin.advance(1000)
    twin._state[8] = np.nan
    out = twin.advance(1000)
    assert not twin.healthy_numerics and twin.numerical_resets == 1
    assert np.all(np.isfinite(out['accel_y']))
    out = twin.advance(1000)
    assert twin.healthy_numerics and np.all(np.isfinite(out['accel_y']))
