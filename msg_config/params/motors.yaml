# Induction machine parameter sets (per-phase T-equivalent circuit values referred to the stator). SI units.
sets:
  0p37kw_4pole:
    description: 0.37 kW, 4-pole, 400 V / 50 Hz squirrel-cage machine, inverter-fed (the paper's machine class)
    source: >-
      Derived, not measured (the paper does not print its identified parameters). Lm, leakages, pole
      pairs, voltage and the loss torque are chosen within the typical range for this size (docs/model.md);
      Rs and R'r are then solved (bearing_twin/model/motor_derivation.py, scipy fsolve on the
      T-equivalent circuit) so that the machine delivers 2.5 N m at 1415 rpm with 71 % efficiency,
      copper losses and bearing/windage friction being the only losses (paper, Sec. 1 and Fig. 4).
    pole_pairs: 2
    rated_line_voltage_v: 400.0
    rated_frequency_hz: 50.0
    stator_resistance_ohm: 30.98
    rotor_resistance_ohm: 15.59
    stator_leakage_h: 0.06
    rotor_leakage_h: 0.06
    magnetizing_inductance_h: 0.7
    # rotor, fan and coupling; the typical order of magnitude for this size (docs/model.md)
    inertia_kg_m2: 1.0e-3
    # the motor's own bearings and windage (healthy), apart from the modelled bearing's Eq. (45) friction
    loss_torque_n_m: 0.03
    viscous_loss_n_m_s: 5.0e-5
    # friction and load torques are smoothed with tanh(omega / this) so that they vanish at standstill
    standstill_speed_rad_s: 0.1
    # inverter: V/f with low-speed boost (fraction of rated phase voltage at 0 Hz), frequency ramp
    vf_boost_fraction: 0.03
    ramp_rate_hz_per_s: 50.0
