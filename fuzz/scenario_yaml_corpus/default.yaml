# The default scenario of issue 3, written out in full (modules/sim/include/skytrack/sim/scenario.hpp
# documents it; a default-constructed skytrack::sim::Scenario is the same, and sim_test checks that).
#   A person walks random way-points (seed 000 VI-D) for 3 minutes. The drone, a seed 000 point mass
#   (90 deg/s yaw rate, 6 m/s), starts 6 m behind at 5 m altitude (seed 000 VI-E) with the gimbal 40 deg
#   down. The first way-point after 60 s leads the walk through a closed 7 m passage at 1.3 m/s (at
#   about 90-110 s, by seed): a full occlusion of about 4.5 s. 24 random trees and two buildings give
#   partial occlusions; a cloud dims the sun from 130 s to 154 s. Video 30 Hz, control 10 Hz (seed 000), 640x360 camera with noise, motion blur, auto exposure,
#   1 % frame drops and 60-70 ms latency.
# Units are in the key names; angles in degrees at this edge only. Lists (occluders, keyframes, passes,
# scripted) replace the defaults when given.
name: default
seed: 1
duration_s: 180
rates:
  video_hz: 30
  control_hz: 10
  physics_hz: 500
world:
  ground:
    texture: procedural
    image_path: ""
    image_width_m: 200
    image_center_n_m: 0
    image_center_e_m: 0
    procedural_size_px: 2048
    procedural_size_m: 51.2
    detail_size_px: 256
    detail_tile_m: 2
    detail_strength: 0
    extent_m: 500
  random_trees:
    count: 24
    area_half_m: 60
    height_min_m: 3
    height_max_m: 6
    crown_radius_min_m: 1
    crown_radius_max_m: 2
    clearance_m: 4
  lighting:
    sun_azimuth_deg: 135
    sun_elevation_deg: 50
    sun: 0.65
    ambient: 0.45
    sky_rgb:
      - 0.62
      - 0.74
      - 0.9
    keyframes:
      - t_s: 0
        sun_scale: 1
        ambient_scale: 1
      - t_s: 130
        sun_scale: 1
        ambient_scale: 1
      - t_s: 136
        sun_scale: 0.35
        ambient_scale: 0.8
      - t_s: 148
        sun_scale: 0.35
        ambient_scale: 0.8
      - t_s: 154
        sun_scale: 1
        ambient_scale: 1
  occluders:
    - shape: box
      n_m: 0
      e_m: 25
      base_m: 0
      height_m: 3
      length_m: 7
      width_m: 3.2
      radius_m: 1.5
      yaw_deg: 0
      color_rgb:
        - 0.66
        - 0.6
        - 0.52
      walkable: true
    - shape: box
      n_m: -25
      e_m: -20
      base_m: 0
      height_m: 6
      length_m: 10
      width_m: 8
      radius_m: 1.5
      yaw_deg: 20
      color_rgb:
        - 0.55
        - 0.55
        - 0.6
      walkable: false
    - shape: box
      n_m: 28
      e_m: -24
      base_m: 0
      height_m: 9
      length_m: 8
      width_m: 12
      radius_m: 1.5
      yaw_deg: 0
      color_rgb:
        - 0.72
        - 0.66
        - 0.58
      walkable: false
target:
  kind: person
  motion: random_waypoints
  start_n_m: 0
  start_e_m: 0
  start_heading_deg: 0
  altitude_m: 0
  random_waypoints:
    area_half_m: 35
    leg_min_m: 6
    leg_max_m: 25
    speed_min_m_s: 0.6
    speed_max_m_s: 1.8
    accel_min_m_s2: 0.2
    accel_max_m_s2: 1
    speed_change_interval_s: 8
    turn_rate_max_deg_s: 90
    pause_probability: 0.15
    pause_min_s: 1
    pause_max_s: 4
    arrive_radius_m: 1
    passes:
      - t_s: 60
        from_n_m: -6.5
        from_e_m: 25
        to_n_m: 6.5
        to_e_m: 25
        speed_m_s: 1.3
  constant_velocity:
    vn_m_s: 1
    ve_m_s: 0
  scripted_smooth: true
  appearance:
    primary_rgb:
      - 0.75
      - 0.12
      - 0.1
    secondary_rgb:
      - 0.12
      - 0.14
      - 0.22
    scale: 1
  scripted:
    []
vehicle:
  model: point_mass
  initial:
    n_m: -6
    e_m: 0
    altitude_m: 5
    yaw_deg: 0
  point_mass:
    speed_max_m_s: 6
    yaw_rate_max_deg_s: 90
    accel_max_m_s2: 3
    vertical_speed_max_m_s: 2
    velocity_time_constant_s: 0.4
    yaw_rate_time_constant_s: 0.1
    altitude_gain_1_s: 1
  quadrotor:
    mass_kg: 2.4
    inertia_xx_kg_m2: 0.06
    inertia_yy_kg_m2: 0.06
    inertia_zz_kg_m2: 0.11
    drag_n_s_m: 0.35
    motor_time_constant_s: 0.03
    thrust_max_to_weight: 2
    tilt_max_deg: 35
    speed_max_m_s: 6
    yaw_rate_max_deg_s: 90
    vertical_speed_max_m_s: 2
    velocity_gain_1_s: 2
    velocity_integral_gain_1_s2: 0.5
    velocity_integral_max_m_s: 2
    attitude_gain_1_s: 8
    yaw_gain_1_s: 4
    rate_gain_1_s: 25
    altitude_gain_1_s: 1
    integration_step_s: 0.001
  ardrone_huang:
    sample_time_s: 0.04
    delay_samples: 0
    longitudinal_kp: -0.08
    longitudinal_ki: -0.04
    lateral_kp: 0.12
    lateral_ki: 0.06
    speed_max_m_s: 6
    yaw_rate_max_deg_s: 90
    vertical_speed_max_m_s: 0.8
    altitude_gain_1_s: 1
  ardrone_pereira:
    sample_time_s: 0.065
    delay_samples: 4
    longitudinal_kp: -0.222
    longitudinal_ki: -0.204
    lateral_kp: 0.61
    lateral_ki: 0.327
    speed_max_m_s: 3
    yaw_rate_max_deg_s: 70
    vertical_speed_max_m_s: 0.8
    altitude_gain_1_s: 0.93
gimbal:
  stabilized: true
  pitch_rate_max_deg_s: 120
  yaw_rate_max_deg_s: 180
  pitch_min_deg: -90
  pitch_max_deg: 30
  yaw_min_deg: -320
  yaw_max_deg: 320
  rate_time_constant_s: 0.03
  angle_gain_1_s: 5
  initial_pitch_deg: -40
  initial_yaw_deg: 0
  mount_x_m: 0.1
  mount_y_m: 0
  mount_z_m: 0.1
camera:
  width_px: 640
  height_px: 360
  hfov_deg: 60
  calibration_file: ""
  near_m: 0.1
  far_m: 800
  render: true
  noise:
    read_sigma_dn: 1.5
    shot_gain_dn: 0.04
  exposure:
    mode: auto
    gain: 1
    target_mean_dn: 115
    time_constant_s: 0.8
    gain_min: 0.3
    gain_max: 4
  motion_blur:
    mode: kernel
    exposure_time_ms: 8
    samples: 4
  faults:
    drop_probability: 0.01
    drop_burst_mean_frames: 1.5
    latency_ms: 60
    latency_jitter_ms: 10
  renderer:
    threads: 0
sensors:
  attitude:
    enabled: true
    rate_hz: 100
    latency_ms: 0
    noise_deg: 0.3
    yaw_noise_deg: 0.8
    yaw_bias_sigma_deg: 2
    gyro_noise_deg_s: 0.5
  barometer:
    enabled: true
    rate_hz: 20
    latency_ms: 0
    noise_m: 0.15
    drift_m_sqrt_s: 0.02
  ultrasonic:
    enabled: true
    rate_hz: 25
    latency_ms: 0
    noise_m: 0.02
    range_min_m: 0.2
    range_max_m: 6
  gps:
    enabled: true
    rate_hz: 5
    latency_ms: 100
    horizontal_sigma_m: 1.2
    vertical_sigma_m: 2.5
    correlation_time_s: 30
    white_sigma_m: 0.2
    velocity_sigma_m_s: 0.1
  velocity:
    enabled: true
    rate_hz: 50
    latency_ms: 0
    noise_m_s: 0.05
  gimbal:
    enabled: true
    rate_hz: 50
    latency_ms: 0
    noise_deg: 0.05
