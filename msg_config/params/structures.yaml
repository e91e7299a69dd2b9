# Masses, stiffnesses and damping of the 5-DOF model (paper Eqs 35-39). Not given by the paper.
sets:
  sawalhi_randall_2008:
    description: shaft, pedestal (outer ring + housing) and a 15 kHz resonator, as restated from Sawalhi & Randall (2008)
    source: >-
      Sawalhi & Randall, Simulating gear and bearing interactions in the presence of faults, Part I,
      MSSP 22 (2008), as restated by public implementations (docs/model.md). Stiffness and damping agree between
      restatements. The masses are restated inconsistently (shaft 3.2638 or 6.2638 kg, pedestal 6.638
      or 12.638 kg); the original table could not be consulted here, the lighter pair is taken (it
      belongs to a bearing and housing closer in size to a 6203). Those values were for a larger
      bearing and another rig.
    shaft_mass_kg: 3.2638
    shaft_stiffness_n_per_m: 7.42e+7
    shaft_damping_n_s_per_m: 1376.8
    pedestal_mass_kg: 6.638
    pedestal_stiffness_n_per_m: 1.51e+7
    pedestal_damping_n_s_per_m: 2210.7
    resonator_mass_kg: 1.0
    resonator_stiffness_n_per_m: 8.8826e+9
    resonator_damping_n_s_per_m: 9424.8
