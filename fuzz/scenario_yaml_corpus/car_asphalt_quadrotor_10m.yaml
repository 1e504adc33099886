# Suite scenario (role: report; issue 18 item 4): a car driving and turning at 2-5 m/s on an asphalt lot
# between buildings at noon, followed by the quadrotor model at 10 m.
#   Tests: a target whose box changes aspect ratio as it turns (4.4 m by 1.8 m), faster than a walker,
#   over a man-made texture with lane markings (straight edges a tracker can lock onto); a 6-DoF vehicle
#   that tilts to accelerate (the camera's gimbal must take out the attitude) at twice the default height;
#   a full occlusion under a car-park roof at about 30 s. The pattern of the issue's external
#   "car at 2-5 m/s, quadrotor at 10 m" scenario.
# Only what differs from the default scenario (default.yaml) is written; lists given here replace the
# default lists.
name: car_asphalt_quadrotor_10m
seed: 1001
duration_s: 60
world:
  ground:
    texture: asphalt
  random_trees:
    count: 6
    area_half_m: 60
  lighting:
    sun_azimuth_deg: 180
    sun_elevation_deg: 75
    sun: 0.7
    ambient: 0.42
    keyframes: []
  occluders:
    # A car-park roof on pillars over the drive at 25-35 m east (the car passes under it, see passes).
    - {shape: box, n_m: 0, e_m: 30, base_m: 3.2, height_m: 0.4, length_m: 12, width_m: 9, yaw_deg: 90,
       color_rgb: [0.62, 0.6, 0.58], walkable: true}
    - {shape: cylinder, n_m: -4.6, e_m: 24.5, height_m: 3.2, radius_m: 0.2, color_rgb: [0.6, 0.6, 0.6]}
    - {shape: cylinder, n_m: 4.6, e_m: 24.5, height_m: 3.2, radius_m: 0.2, color_rgb: [0.6, 0.6, 0.6]}
    - {shape: cylinder, n_m: -4.6, e_m: 35.5, height_m: 3.2, radius_m: 0.2, color_rgb: [0.6, 0.6, 0.6]}
    - {shape: cylinder, n_m: 4.6, e_m: 35.5, height_m: 3.2, radius_m: 0.2, color_rgb: [0.6, 0.6, 0.6]}
    - {shape: box, n_m: -30, e_m: -20, height_m: 8, length_m: 14, width_m: 10, yaw_deg: 10,
       color_rgb: [0.55, 0.55, 0.6]}
    - {shape: box, n_m: 32, e_m: -26, height_m: 12, length_m: 10, width_m: 14,
       color_rgb: [0.72, 0.66, 0.58]}
    - {shape: box, n_m: 35, e_m: 30, height_m: 6, length_m: 16, width_m: 8, yaw_deg: 35,
       color_rgb: [0.7, 0.5, 0.42]}
target:
  kind: car
  motion: random_waypoints
  start_heading_deg: 0
  random_waypoints:
    area_half_m: 40
    leg_min_m: 15
    leg_max_m: 40
    speed_min_m_s: 2
    speed_max_m_s: 5
    accel_min_m_s2: 0.5
    accel_max_m_s2: 1.5
    speed_change_interval_s: 10
    turn_rate_max_deg_s: 35
    pause_probability: 0.1
    pause_min_s: 1
    pause_max_s: 3
    arrive_radius_m: 2
    passes:
      - {t_s: 25, from_n_m: 0, from_e_m: 20, to_n_m: 0, to_e_m: 42, speed_m_s: 3}
  appearance:
    primary_rgb: [0.15, 0.3, 0.7]
    secondary_rgb: [0.1, 0.12, 0.15]
vehicle:
  model: quadrotor
  initial:
    n_m: -10
    e_m: 0
    altitude_m: 10
gimbal:
  initial_pitch_deg: -45
