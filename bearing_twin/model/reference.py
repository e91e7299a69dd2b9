"""Reference solutions of the twin's equations, to measure the fast integrator against.

- ``reference_run``: all states in one classic RK4 at a step ``n_ref`` times smaller than the output
  period (compiled), every term evaluated at every stage.
- ``solve_ivp_run``: the same equations as a plain numpy right-hand side integrated by
  ``scipy.integrate.solve_ivp`` (the way public Python bearing simulators do it); an independent
  implementation of the physics as well as a speed baseline.
"""
import math

import numpy as np
from scipy.integrate import solve_ivp

from bearing_twin.model import kernels as K
from bearing_twin.model.twin import Twin


def _ideal(config):
    """The same configuration seen through an ideal sensor (raw ring acceleration, no noise)."""
    from dataclasses import replace
    from bearing_twin.model.params import SensorParams
    return replace(config, sensor=SensorParams(0.0, False, 0.4, 0.0, 0.0))


def fast_run(config, n_samples, substeps=None):
    """Raw outer-ring acceleration y and x, speed, friction torque from the twin's own integrator."""
    from dataclasses import replace
    cfg = _ideal(config)
    if substeps is not None:
        cfg = replace(cfg, bearing_substeps=int(substeps))
    out = Twin(cfg).advance(n_samples)
    return {'accel_y': out['accel_raw_y'], 'accel_x': out['accel_x'], 'speed': out['speed'],
            'torque_friction': out['torque_friction']}


def reference_run(config, n_samples, n_ref=100):
    twin = Twin(_ideal(config))
    out = np.empty((n_samples, 4))
    st = twin._state.copy()
    K.run_reference(twin._prm, twin._faults, st, n_samples, int(n_ref), twin._seed,
                    twin._supply_hz(twin.speed_setpoint), twin.load_torque, out)
    return {'accel_y': out[:, 0], 'accel_x': out[:, 1], 'speed': out[:, 2], 'torque_friction': out[:, 3]}


def relative_l2(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


class NumpyModel:
    """The equations of kernels.py written out in numpy, for scipy.integrate.solve_ivp."""

    def __init__(self, twin):
        self.p = twin._prm
        self.faults = twin._faults
        self.seed = twin._seed
        self.f_set = twin._supply_hz(twin.speed_setpoint)
        self.t_load = twin.load_torque
        self.a, self.b, self.g = __import__('bearing_twin.model.twin', fromlist=['x']).structure_matrices(
            self.p)
        self.nb = int(self.p[K.P_NB])
        self.fe0 = twin._state[K.S_FE]

    def forces(self, y):
        p, nb = self.p, self.nb
        theta = y[5]
        cage = p[K.P_CAGE] * theta
        slips = np.array([K.ball_slip(p, self.seed, cage, i) for i in range(nb)])
        phi = cage + 2 * math.pi * np.arange(nb) / nb + slips
        depth, slope = np.zeros(nb), np.zeros(nb)
        for j, f in enumerate(self.faults):
            loc, shape, ang, width, h0, elem, scatter = f
            if loc == K.LOC_ELEMENT:
                psi = p[K.P_SPIN] * theta + ang
                for side, a in enumerate((psi, psi - math.pi)):
                    turns, r = divmod(a, 2 * math.pi)
                    if r < width:
                        h = h0 * K.pass_depth_factor(self.seed, scatter, j, int(elem), 2 * int(turns) + side)
                        depth[int(elem)] += h * _profile(shape, r / width)
                        slope[int(elem)] += h * p[K.P_SPIN] / width * _slope(shape, r / width)
            else:
                ref = ang + (theta if loc == K.LOC_INNER else 0.0)
                rate = p[K.P_CAGE] - (1.0 if loc == K.LOC_INNER else 0.0)
                turns, rel = np.divmod(phi - ref, 2 * math.pi)
                for i in np.flatnonzero(rel < width):
                    h = h0 * K.pass_depth_factor(self.seed, scatter, j, int(i), int(turns[i]))
                    depth[i] += h * _profile(shape, rel[i] / width)
                    slope[i] += h * rate / width * _slope(shape, rel[i] / width)
        dx, dy = y[6] - y[8], y[7] - y[9]
        c, s = np.cos(phi), np.sin(phi)
        d = dx * c + dy * s - p[K.P_CLEAR] - depth
        f = np.where(d > 0, p[K.P_KRE] * np.maximum(d, 0) ** p[K.P_GAMMA], 0.0)
        torque = np.sum(f * (p[K.P_CAGE] * (dy * c - dx * s) - slope))
        return np.sum(f * c), np.sum(f * s), np.sum(f), torque

    def supply_hz(self, t):
        step = self.p[K.P_RAMP] * t
        return self.fe0 + float(np.clip(self.f_set - self.fe0, -step, step))

    def rhs(self, t, y):
        p = self.p
        fe = self.supply_hz(t)
        we, wr = 2 * math.pi * fe, p[K.P_POLES] * y[4]
        ls, lr, lm = p[K.P_LS], p[K.P_LR], p[K.P_LM]
        den = ls * lr - lm * lm
        isd, isq = (lr * y[0] - lm * y[2]) / den, (lr * y[1] - lm * y[3]) / den
        ird, irq = (ls * y[2] - lm * y[0]) / den, (ls * y[3] - lm * y[1]) / den
        v = min(p[K.P_VBOOST] + (p[K.P_VRATED] - p[K.P_VBOOST]) * abs(fe) / p[K.P_FRATED], p[K.P_VRATED])
        fx, fy, fn, t_contact = self.forces(y)
        sgn = math.tanh(y[4] / p[K.P_W0])
        tem = 1.5 * p[K.P_POLES] * lm * (isq * ird - isd * irq)
        dw = (tem - self.t_load * sgn - p[K.P_MU] * p[K.P_RFRIC] * fn * sgn - t_contact
              - p[K.P_TLOSS] * sgn - p[K.P_BLOSS] * y[4]) / p[K.P_J]
        elec = [v - p[K.P_RS] * isd + we * y[1], -p[K.P_RS] * isq - we * y[0],
                -p[K.P_RR] * ird + (we - wr) * y[3], -p[K.P_RR] * irq - (we - wr) * y[2]]
        ux, uy = K.unbalance_force(p, y[4], y[5])
        bear = self.a @ y[6:] + self.b @ np.array([fx, fy, ux, uy]) + self.g
        return np.concatenate([elec, [dw, y[4]], bear])


def _profile(shape, u):
    if shape == K.SHAPE_RECT:
        return np.ones_like(u)
    if shape == K.SHAPE_TRI:
        return 1.0 - np.abs(2.0 * u - 1.0)
    return 4.0 * u * (1.0 - u)


def _slope(shape, u):
    if shape == K.SHAPE_RECT:
        return np.zeros_like(u)
    if shape == K.SHAPE_TRI:
        return np.where(u < 0.5, 2.0, -2.0)
    return 4.0 - 8.0 * u


def solve_ivp_run(config, n_samples, method='RK45', rtol=1e-6, atol=1e-12, max_step=2e-6):
    twin = Twin(_ideal(config))
    model = NumpyModel(twin)
    y0 = np.concatenate([twin._state[:K.N_ELECTROMECH], twin._state[K.BEARING]])
    fs = twin.sample_rate_hz
    t_eval = np.arange(1, n_samples + 1) / fs
    sol = solve_ivp(model.rhs, (0.0, t_eval[-1]), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    max_step=max_step)
    vyp = K.N_ELECTROMECH + K.S_VYP - K.S_XS           # the outer ring's y velocity in the 16 states
    acc = np.array([model.rhs(t, sol.y[:, k])[vyp] for k, t in enumerate(t_eval)])
    return {'accel_y': acc, 'speed': sol.y[4], 'nfev': sol.nfev, 'success': sol.success}
