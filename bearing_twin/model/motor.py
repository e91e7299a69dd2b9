"""Induction machine: T-equivalent circuit (steady state), V/f inverter law, dq/abc transforms.

The dynamic dq equations themselves are in kernels.py (compiled); this module holds the closed forms that
set initial states and that the tests hold the dq model against.
"""
import math

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from bearing_twin.errors import UserError


def vf_voltage_peak(motor, f_hz):
    """Peak phase voltage of the V/f characteristic with low-speed boost, clipped at rated voltage."""
    v_rated = motor.rated_line_voltage_v / math.sqrt(3.0)
    v_boost = motor.vf_boost_fraction * v_rated
    v = v_boost + (v_rated - v_boost) * abs(f_hz) / motor.rated_frequency_hz
    return math.sqrt(2.0) * min(v, v_rated)


def equivalent_circuit(motor, f_hz, v_phase_rms, slip):
    """Per-phase T-equivalent circuit at supply frequency f_hz and slip.

    Returns dict: torque (N m, electromagnetic), stator and rotor current (A rms), input power (W),
    air-gap power (W), stator and rotor copper losses (W).
    """
    w = 2 * math.pi * f_hz
    zs = motor.stator_resistance_ohm + 1j * w * motor.stator_leakage_h
    zm = 1j * w * motor.magnetizing_inductance_h
    zr = motor.rotor_resistance_ohm / slip + 1j * w * motor.rotor_leakage_h
    i_s = v_phase_rms / (zs + zm * zr / (zm + zr))
    i_r = i_s * zm / (zm + zr)
    p_ag = 3 * abs(i_r) ** 2 * motor.rotor_resistance_ohm / slip
    torque = p_ag * motor.pole_pairs / w
    return {
        'torque': torque,
        'stator_current': abs(i_s),
        'rotor_current': abs(i_r),
        'power_in': 3 * (v_phase_rms * i_s.conjugate()).real,
        'power_airgap': p_ag,
        'stator_copper_loss': 3 * abs(i_s) ** 2 * motor.stator_resistance_ohm,
        'rotor_copper_loss': slip * p_ag,
    }


def mechanical_loss_torque(motor, omega):
    """Motor's own bearing and windage loss (healthy), N m; the model's bearing friction comes on top."""
    return motor.loss_torque_n_m * math.tanh(omega / motor.standstill_speed_rad_s) \
        + motor.viscous_loss_n_m_s * omega


def steady_speed(motor, f_hz, load_torque, extra_friction=0.0):
    """Mechanical speed (rad/s) at which the equivalent-circuit torque balances load and losses, on
    the stable side of breakdown; UserError where the load exceeds the breakdown (or, driving the
    machine, the pull-out) torque."""
    v = vf_voltage_peak(motor, f_hz) / math.sqrt(2.0)
    w_sync = 2 * math.pi * f_hz / motor.pole_pairs

    def balance(slip):
        omega = (1 - slip) * w_sync
        return (equivalent_circuit(motor, f_hz, v, slip)['torque'] - load_torque
                - extra_friction - mechanical_loss_torque(motor, omega))

    at_sync = balance(1e-9)
    if at_sync * balance(0.5) < 0:
        slip = brentq(balance, 1e-9, 0.5, xtol=1e-14)
        return (1 - slip) * w_sync
    # Beyond the usual bracket: a load that drives the machine (negative slip) or one near breakdown.
    # The stable point lies between synchronous speed and the breakdown slip on the side the load
    # pushes, where the torque is largest; a load beyond that torque has no steady state.
    side = 1.0 if at_sync < 0 else -1.0
    peak = minimize_scalar(lambda s: -side * equivalent_circuit(motor, f_hz, v, side * s)['torque'],
                           bounds=(1e-6, 1.0), method='bounded', options={'xatol': 1e-9})
    s_peak = side * float(peak.x)
    if balance(s_peak) * balance(side * 1e-9) > 0:
        kind = 'breakdown' if side > 0 else 'pull-out (as a generator)'
        raise UserError(f'load torque {load_torque:g} N m: the motor has no steady speed at '
                        f'{f_hz:g} Hz (its {kind} torque there is {abs(peak.fun):.3g} N m): give a smaller '
                        'load, or a start speed to run from (operating.initial_speed_rpm)')
    slip = brentq(balance, *sorted((side * 1e-9, s_peak)), xtol=1e-14)
    return (1 - slip) * w_sync


def dq_steady_state(motor, f_hz, omega_mech):
    """Steady flux linkages [lsd, lsq, lrd, lrq] of the dq equations in the supply frame (u = (V, 0)).

    Solves 0 = u - R i + w J lambda for the squirrel cage, i.e. the dq model itself at rest, so the
    dynamic model starts without a transient when the twin starts at speed.
    """
    we = 2 * math.pi * f_hz
    wr = motor.pole_pairs * omega_mech
    ls = motor.stator_leakage_h + motor.magnetizing_inductance_h
    lr = motor.rotor_leakage_h + motor.magnetizing_inductance_h
    lm = motor.magnetizing_inductance_h
    inv = np.linalg.inv(np.array([[ls, 0, lm, 0], [0, ls, 0, lm], [lm, 0, lr, 0], [0, lm, 0, lr]]))
    rs, rr = motor.stator_resistance_ohm, motor.rotor_resistance_ohm
    res = np.diag([rs, rs, rr, rr]) @ inv
    rot = np.zeros((4, 4))
    rot[0, 1], rot[1, 0] = we, -we
    rot[2, 3], rot[3, 2] = we - wr, -(we - wr)
    u = np.array([vf_voltage_peak(motor, f_hz), 0.0, 0.0, 0.0])
    return np.linalg.solve(res - rot, u)


def abc_currents(i_d, i_q, theta_e):
    """Phase currents from dq currents (amplitude-invariant inverse Park and Clarke transforms)."""
    i_alpha = i_d * np.cos(theta_e) - i_q * np.sin(theta_e)
    i_beta = i_d * np.sin(theta_e) + i_q * np.cos(theta_e)
    s3 = math.sqrt(3.0) / 2
    return i_alpha, -0.5 * i_alpha + s3 * i_beta, -0.5 * i_alpha - s3 * i_beta
