# ROS parameters of twin_node: `ros2 run bearing_twin twin_node --ros-args --params-file msg_config/twin_node.yaml`
# (or `python -m bearing_twin.ros.twin_node --ros-args --params-file ...`). '/**/twin_node' matches the node
# in any namespace (-r __ns:=/line1/motor3). SI units; the unit is part of every name.
# Read-only after start: everything but faults, speed_setpoint_rad_s and load_torque_n_m.
/**/twin_node:
  ros__parameters:
    # --- the model configuration (bearing_twin.model.config.load_config)
    scenario: healthy             # msg_config/scenarios/<name>.yaml; ignored when config_file is set
    config_file: ''               # a scenario YAML file of your own
    config_overrides: ['operating.external_load_y_n=0.0']   # dotted key=value, as `--set` of the CLI
    bearing: ''                   # parameter sets of msg_config/params; '' keeps the scenario's
    motor: ''
    structure: ''
    sensor: ''
    seed: -1                      # -1: simulation.seed of the configuration
    sample_rate_hz: 0.0           # 0: simulation.sample_rate_hz of the configuration (50 kHz by default)
    # faults: one string each, location [shape] [length_mm=..] [angle_deg=..] [depth_mm=..] [element_index=..]
    #   [depth_scatter=..]
    # (not given: the scenario's faults). Changeable at run time: ros2 param set /twin_node faults "['outer_race']"
    faults: ['outer_race parabolic length_mm=1.0 angle_deg=270']
    # --- run-time operating point (also the cmd/speed and cmd/load topics)
    speed_setpoint_rad_s: 157.07963267948966   # 1500 rpm
    load_torque_n_m: 0.0
    # --- the node
    chunk_period_s: 0.02          # simulated time per tick; 1000 samples at 50 kHz
    realtime: true                # false: as fast as possible, with /clock
    publish_clock: false          # /clock in real-time mode too
    frame_id: bearing_housing
    signals_rate_hz: 5000.0       # motor/signals: every (sample_rate / signals_rate)-th sample
    health_period_s: 1.0          # the twin's own status on /diagnostics
    max_catch_up_chunks: 50       # chunks computed back to back when late, between callback rounds
