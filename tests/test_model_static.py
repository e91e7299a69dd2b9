"""The static bearing state: the structure matrices are the kernel's equations; a failed solve raises."""
import numpy as np
import pytest

from bearing_twin.errors import UserError
from bearing_twin.model import kernels as K
from bearing_twin.model.config import load_config
from bearing_twin.model.twin import Twin, static_bearing_state, structure_matrices


@pytest.fixture(scope='module')
def twin():
    return Twin(load_config('default'))


def test_structure_matrices_reproduce_the_kernel_equations(twin):
    p = twin._prm
    a, b, g = structure_matrices(p)
    rng = np.random.default_rng(1)
    for _ in range(5):
        x, f = rng.normal(size=K.N_BEARING) * 1e-6, rng.normal(size=4) * 100.0
        dy = np.empty(K.N_BEARING)
        K.bearing_rhs(p, x, *f, dy)
        np.testing.assert_allclose(a @ x + b @ f + g, dy, rtol=1e-12, atol=1e-12 * np.abs(dy).max())


def test_the_initial_bearing_state_is_balanced(twin):
    a, b, g = structure_matrices(twin._prm)
    st = twin._state
    acc = (a @ st[K.BEARING] + b[:, :2] @ st[[K.S_FX, K.S_FY]] + g)[5:]
    assert np.abs(acc).max() < 1e-6                    # m/s^2, against gravity's 9.8


def test_a_bearing_that_cannot_carry_the_load_raises(twin):
    p = twin._prm.copy()
    p[K.P_KRE] = 0.0                                    # no contact stiffness, no shaft support: it falls
    with pytest.raises(UserError, match='no static equilibrium'):
        static_bearing_state(p, twin._faults, 0.0, 0, shaft_support=False)
