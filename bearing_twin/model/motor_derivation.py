"""How the 0.37 kW motor set was derived: solve Rs and R'r for the paper's rated point.

The paper gives the rated point (about 1415 rpm, 2.5 N m) and the efficiency there (71 % with healthy
bearings, Fig. 4), not the identified parameters. With the inductances, pole pairs, supply and loss
torque fixed at typical values for this size (docs/model.md), the two resistances are the unknowns that
make the T-equivalent circuit deliver that torque at that speed with that efficiency; copper losses and
friction (the motor's own, plus the modelled bearing's Eq. 45 friction) are the only losses.
"""
import math
from types import SimpleNamespace

from scipy.optimize import fsolve

from bearing_twin.model.motor import equivalent_circuit, mechanical_loss_torque

RATED_SPEED_RPM = 1415.0
RATED_TORQUE_N_M = 2.5
RATED_EFFICIENCY = 0.71
# Eq. (45) friction of the healthy 6203 at that point, as the twin computes it (mu r sum F_N)
BEARING_FRICTION_N_M = 5.2e-4


def derive_resistances(fixed: dict):
    """Return (Rs, R'r) in ohm for the motor parameters ``fixed`` (all but the two resistances)."""
    f = fixed['rated_frequency_hz']
    v = fixed['rated_line_voltage_v'] / math.sqrt(3)
    w_sync = 2 * math.pi * f / fixed['pole_pairs']
    omega = RATED_SPEED_RPM * 2 * math.pi / 60
    slip = 1 - omega / w_sync

    def residual(x):
        m = SimpleNamespace(**fixed, stator_resistance_ohm=x[0], rotor_resistance_ohm=x[1])
        ec = equivalent_circuit(m, f, v, slip)
        losses = mechanical_loss_torque(m, omega) + BEARING_FRICTION_N_M
        return [ec['torque'] - RATED_TORQUE_N_M - losses, RATED_TORQUE_N_M * omega / ec['power_in']
                - RATED_EFFICIENCY]

    rs, rr = fsolve(residual, [25.0, 20.0], xtol=1e-12)
    return float(rs), float(rr)
