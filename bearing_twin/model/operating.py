"""Operating points given as the shaft speed one wants, not the supply set-point that gives it."""
from dataclasses import replace

SPEED_ITERATIONS = 3


def setpoint_for_shaft_speed(cfg, shaft_rad_s, load_torque_n_m=None):
    """The configuration whose steady shaft speed (at its load) is shaft_rad_s: the set-point raised by
    the motor's slip (a few fixed-point steps on the twin's own steady state, so friction and load
    torques are those the twin computes)."""
    from bearing_twin.model.twin import Twin
    if load_torque_n_m is not None:
        cfg = replace(cfg, load_torque_n_m=load_torque_n_m)
    sp = shaft_rad_s
    for _ in range(SPEED_ITERATIONS):
        c = replace(cfg, speed_setpoint_rad_s=sp, initial_speed_rad_s=None)
        sp += shaft_rad_s - Twin(c).shaft_hz * 2 * 3.141592653589793
    return replace(cfg, speed_setpoint_rad_s=sp, initial_speed_rad_s=None)
