# ROS parameters of analysis_node: `ros2 run bearing_twin analysis_node --ros-args --params-file
# msg_config/analysis_node.yaml`. Changeable at run time: window_s, hop_s, shaft_speed_rad_s, detector.*
/**/analysis_node:
  ros__parameters:
    bearing: 6203_paper           # msg_config/params/bearings.yaml (6205 for the CWRU drive end)
    vibration_field: accel_y      # field of bearing/vibration to analyse (a recording may call it accel)
    shaft_speed_rad_s: 0.0        # 0: mean of motor/speed over the window; > 0: this fixed speed
    sample_rate_hz: 0.0           # 0: from the t_offset field of the clouds
    window_s: 0.0                 # 0: the shortest the current speed needs (minimum_duration_s)
    min_window_s: 0.5
    max_window_s: 4.0             # also how much is buffered
    hop_s: 0.5                    # data time between two verdicts
    status_name: ''               # '' -> '<namespace>/bearing'
    publish_spectrum: true
    # bearing_twin.analysis.detector.DetectorSettings (each field is a parameter detector.<field>)
    detector:
      pfa: 0.001                  # probability that a window without a fault is flagged
