"""Induction machine: the dq model against the T-equivalent circuit, no-load speed, the rated point."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bearing_twin.model import kernels as K
from bearing_twin.model.config import load_config
from bearing_twin.errors import UserError
from bearing_twin.model.motor import equivalent_circuit, mechanical_loss_torque, steady_speed, vf_voltage_peak
from bearing_twin.model.motor_derivation import derive_resistances
from bearing_twin.model.twin import Twin, parameter_vector

RPM = 2 * math.pi / 60


@pytest.fixture(scope='module')
def cfg():
    return load_config('healthy')


@pytest.mark.parametrize('slip', [0.01, 0.03, 0.0567, 0.1, 0.3])
def test_dq_steady_state_torque_equals_equivalent_circuit(cfg, slip):
    """Integrate the compiled dq equations at a fixed rotor speed until the transient has gone."""
    prm = parameter_vector(cfg)
    motor = cfg.motor
    fe = motor.rated_frequency_hz
    omega = (1 - slip) * 2 * math.pi * fe / motor.pole_pairs
    dy = np.empty(6)

    def rhs(t, y):
        yy = np.concatenate([y, [omega, 0.0]])
        K.electromech_rhs(prm, yy, fe, 0.0, 0.0, 0.0, dy)
        return dy[:4].copy()

    sol = solve_ivp(rhs, (0, 1.5), np.zeros(4), method='DOP853', rtol=1e-10, atol=1e-12)
    y = sol.y[:, -1]
    ls, lr, lm = prm[K.P_LS], prm[K.P_LR], prm[K.P_LM]
    den = ls * lr - lm * lm
    isd, isq = (lr * y[0] - lm * y[2]) / den, (lr * y[1] - lm * y[3]) / den
    ird, irq = (ls * y[2] - lm * y[0]) / den, (ls * y[3] - lm * y[1]) / den
    t_dq = 1.5 * motor.pole_pairs * lm * (isq * ird - isd * irq)
    v_rms = vf_voltage_peak(motor, fe) / math.sqrt(2)
    t_ec = equivalent_circuit(motor, fe, v_rms, slip)['torque']
    assert t_ec > 0
    assert abs(t_dq - t_ec) / t_ec < 0.005


def test_no_load_speed_close_to_synchronous(cfg):
    twin = Twin(cfg)
    twin.advance(10000)
    speed = twin.advance(25000)['speed'].mean() / RPM
    assert 1495.0 < speed < 1500.0


def _settle(overrides, duration=1.5):
    cfg = load_config('healthy', overrides=overrides)
    twin = Twin(cfg)
    fs = twin.sample_rate_hz
    twin.advance(int(duration * fs))
    return twin.advance(int(0.5 * fs))


def test_rated_point_speed_and_efficiency():
    """Paper: about 1415 rpm at 2.5 N m, 71 % efficiency with healthy bearings. Start off the point
    (1300 rpm, supply at 43 Hz) so that the dq model itself has to find it."""
    out = _settle(['operating.load_torque_n_m=2.5', 'operating.initial_speed_rpm=1300'])
    speed = out['speed'].mean() / RPM
    efficiency = out['power_out'].mean() / out['power_in'].mean()
    assert abs(speed - 1415.0) <= 5.0
    assert abs(efficiency - 0.71) <= 0.015


def test_load_increases_slip_as_the_circuit_predicts():
    speeds = [_settle([f'operating.load_torque_n_m={t}'], 0.8)['speed'].mean() / RPM for t in (0.5, 1.5)]
    assert speeds[0] > speeds[1]
    assert 1470 < speeds[0] < 1495 and 1430 < speeds[1] < 1470


@pytest.mark.parametrize('load', [-3.0, -1.0, 0.0, 2.5, 5.0, 5.7])
def test_steady_speed_balances_the_circuit_torque_on_the_stable_side(cfg, load):
    """Driven (negative load: above synchronous speed), rated, and close to the 5.8 N m breakdown
    torque: the equivalent circuit's torque at the speed found equals load plus losses, and the slip
    lies between zero and the breakdown slip (the stable branch)."""
    motor, f = cfg.motor, cfg.motor.rated_frequency_hz
    w_sync = 2 * math.pi * f / motor.pole_pairs
    omega = steady_speed(motor, f, load)
    slip = 1 - omega / w_sync
    v = vf_voltage_peak(motor, f) / math.sqrt(2)
    torque = equivalent_circuit(motor, f, v, slip)['torque']
    assert torque == pytest.approx(load + mechanical_loss_torque(motor, omega), abs=1e-6)
    slips = np.linspace(1e-4, 0.6, 6000) * (1 if slip > 0 else -1)
    t = [abs(equivalent_circuit(motor, f, v, s)['torque']) for s in slips]
    assert abs(slip) <= abs(slips[int(np.argmax(t))]) + 1e-3


@pytest.mark.parametrize('load, kind', [(6.5, 'breakdown'), (-40.0, 'pull-out')])
def test_a_load_beyond_breakdown_is_refused_with_the_reason(cfg, load, kind):
    with pytest.raises(UserError, match=f'no steady speed.*{kind}'):
        steady_speed(cfg.motor, cfg.motor.rated_frequency_hz, load)
    with pytest.raises(UserError, match='no steady speed'):
        Twin(load_config('healthy', overrides=[f'operating.load_torque_n_m={load}']))


def test_motor_set_is_the_derivation(cfg):
    """The YAML resistances are the ones the documented derivation gives (to their 4 digits)."""
    fixed = {k: getattr(cfg.motor, k) for k in cfg.motor.__dataclass_fields__
             if k not in ('stator_resistance_ohm', 'rotor_resistance_ohm')}
    rs, rr = derive_resistances(fixed)
    assert rs == pytest.approx(cfg.motor.stator_resistance_ohm, rel=2e-3)
    assert rr == pytest.approx(cfg.motor.rotor_resistance_ohm, rel=2e-3)


def test_phase_currents_are_balanced_three_phase(cfg):
    out = Twin(cfg).advance(20000)
    ia, ib, ic = out['current_a'], out['current_b'], out['current_c']
    assert np.max(np.abs(ia + ib + ic)) < 1e-9
    rms = [np.sqrt(np.mean(i[5000:] ** 2)) for i in (ia, ib, ic)]
    assert max(rms) / min(rms) < 1.01
