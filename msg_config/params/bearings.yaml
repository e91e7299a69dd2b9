# Rolling-element bearing geometries. SI units; the unit is part of every key.
# Fault frequencies are computed from these in bearing_twin/model/bearing_geometry.py (one place).
sets:
  6203_paper:
    description: 6203 deep-groove ball bearing as printed in the paper (Table 1)
    source: Floh & Weiss, Simulating Rolling Element Bearing Defects in Induction Machines, Table 1
    n_elements: 8
    element_diameter_m: 6.76e-3
    pitch_diameter_m: 29.74e-3
    contact_angle_rad: 0.0
    element_type: ball
    # Table 1, kRE; a Hertz estimate for a 6203 gives about 9e9 N/m^1.5 (docs/model.md); the paper's is kept.
    contact_stiffness_n_per_m_pow: 1.89e+10
    # Not in the paper. Operating clearance: a 6203 has 3-18 um unmounted (ISO 5753-1, group N); the
    # interference fit of the inner ring takes most of it, so 2 um is taken for the mounted bearing.
    radial_clearance_m: 2.0e-6
  '6203':
    description: SKF 6203-2RS JEM (fan-end bearing of the CWRU rig)
    source: CWRU Bearing Data Center, bearing specifications (0.2656 in ball, 1.122 in pitch, 8 balls)
    n_elements: 8
    element_diameter_m: 6.746e-3
    pitch_diameter_m: 28.499e-3
    contact_angle_rad: 0.0
    element_type: ball
    contact_stiffness_n_per_m_pow: 1.89e+10
    radial_clearance_m: 2.0e-6   # mounted operating clearance, as for 6203_paper
  '6205':
    description: SKF 6205-2RS JEM (drive-end bearing of the CWRU rig, the bearing of ../shared/data/cwru)
    source: CWRU Bearing Data Center, bearing specifications (0.3126 in ball, 1.537 in pitch, 9 balls)
    n_elements: 9
    element_diameter_m: 7.940e-3
    pitch_diameter_m: 39.040e-3
    contact_angle_rad: 0.0
    element_type: ball
    # No published value for this rig; the paper's 6203 value is kept (a Hertz estimate is of the same order).
    contact_stiffness_n_per_m_pow: 1.89e+10
    # 5-20 um unmounted (ISO 5753-1, group N), mostly taken up by the fit: 2 um mounted, as for the 6203.
    radial_clearance_m: 2.0e-6
