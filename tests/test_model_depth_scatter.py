"""Depth scatter of a spall (faults.py): each ball reaches its own fraction u^s of the depth on each
encounter. Checked: the fraction's distribution, that it is drawn once per encounter (a run still
converges with the step and the independent numpy model agrees), that s = 0 is the paper's model bit
for bit, and what irregular impacts do to the signal (more impulsive, lines lower over the envelope's
floor)."""
import math

import numpy as np
import pytest
import scipy.stats

from bearing_twin.analysis.detector import diagnose
from bearing_twin.errors import UserError
from bearing_twin.model import kernels as K
from bearing_twin.model.config import load_config
from bearing_twin.model.faults import Fault
from bearing_twin.model.reference import fast_run, relative_l2, solve_ivp_run
from bearing_twin.model.twin import Twin


@pytest.mark.parametrize('s', [0.5, 2.0])
def test_depth_fraction_is_u_to_the_scatter(s):
    """Mean 1 / (1 + s) and mean square 1 / (1 + 2 s) over 20000 encounters (E u^(k s) = 1 / (1 + k s)),
    within 4 standard errors; every fraction in (0, 1]."""
    m = np.array([K.pass_depth_factor(7, s, 0, 3, n) for n in range(20000)])
    assert np.all((m > 0) & (m <= 1))
    for k in (1, 2):
        v = m ** k
        assert abs(v.mean() - 1 / (1 + k * s)) < 4 * v.std() / math.sqrt(v.size)


def test_fraction_is_fixed_per_encounter_and_differs_between_them():
    a = [K.pass_depth_factor(1, 1.0, 0, 2, 5) for _ in range(3)]
    assert a[0] == a[1] == a[2]
    assert len({K.pass_depth_factor(1, 1.0, 0, 2, n) for n in range(50)}) == 50
    assert K.pass_depth_factor(1, 1.0, 0, 2, 5) != K.pass_depth_factor(1, 1.0, 1, 2, 5)   # per fault
    assert K.pass_depth_factor(1, 1.0, 0, 2, 5) != K.pass_depth_factor(1, 1.0, 0, 3, 5)   # per ball
    assert K.pass_depth_factor(1, 0.0, 0, 2, 5) == 1.0


def _cfg(location, scatter, extra=()):
    return load_config('cwru_6205', overrides=(f'faults.0.location={location}', 'faults.0.length_mm=0.3',
                                               f'faults.0.depth_scatter={scatter}', *extra))


def test_zero_scatter_is_the_regular_model_bit_for_bit():
    plain = Twin(load_config('cwru_6205', overrides=('faults.0.length_mm=0.3',))).advance(6000)
    zero = Twin(_cfg('outer_race', 0.0)).advance(6000)
    for key in plain:
        assert np.array_equal(plain[key], zero[key]), key


@pytest.mark.parametrize('location', ['outer_race', 'inner_race', 'rolling_element'])
def test_scattered_run_converges_with_the_step(location):
    """The fraction changes only between encounters, never inside one: halving the bearing step moves the
    acceleration as little as it does without scatter (< 2 %)."""
    cfg = _cfg(location, 2.0, ('operating.speed_setpoint_rpm=1500',))
    a = fast_run(cfg, 6000, substeps=8)['accel_y']
    b = fast_run(cfg, 6000, substeps=16)['accel_y']
    assert relative_l2(a, b) < 0.02


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_independent_numpy_model_draws_the_same_encounters():
    """The numpy implementation (its own encounter count) against the compiled one, 20 ms."""
    cfg = load_config('default', overrides=('faults.0.depth_scatter=2.0',))
    ivp = solve_ivp_run(cfg, 1000, method='DOP853', rtol=1e-8, atol=1e-13, max_step=2e-6)
    assert ivp['success']
    fast = fast_run(cfg, 1000, substeps=4 * cfg.bearing_substeps)
    assert relative_l2(ivp['accel_y'], fast['accel_y']) < 0.02


def _look(scatter):
    cfg = _cfg('outer_race', scatter)
    fs = cfg.sample_rate_hz
    out = Twin(cfg).advance(int(3 * fs))
    a = np.asarray(out['accel_y'])[int(fs):]
    d = diagnose(a, fs, float(np.mean(out['speed'])) / (2 * math.pi), cfg.geometry)
    return (scipy.stats.kurtosis(a, fisher=False), np.abs(a - a.mean()).max() / a.std(),
            d.verdict, d.indicators['outer_race']['harmonics_db_over_floor'][0])


@pytest.mark.slow
def test_irregular_impacts_are_more_impulsive_and_their_lines_stand_lower():
    """Impacts of unequal strength: kurtosis and crest factor rise (E m^4 / (E m^2)^2 > 1), and part of
    the envelope's line power moves into its continuous floor, so BPFO stands lower over it; the
    fault is still found."""
    k0, c0, v0, db0 = _look(0.0)
    k4, c4, v4, db4 = _look(4.0)
    assert v0 == v4 == 'outer_race'
    assert k4 > 1.5 * k0 and c4 > 1.3 * c0
    assert db4 < db0 - 6.0


@pytest.mark.parametrize('value', [-0.1, 11.0])
def test_bad_scatter_is_refused(value):
    with pytest.raises(UserError, match='depth_scatter'):
        Fault(depth_scatter=value)


def test_fault_string_carries_the_scatter():
    f = Fault.parse('outer_race rectangular length_mm=0.3 depth_scatter=1.5')
    assert f.depth_scatter == 1.5
    assert Fault.parse(str(f)) == f
    assert 'depth_scatter' not in str(Fault())
