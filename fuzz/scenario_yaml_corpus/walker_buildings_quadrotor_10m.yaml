# Suite scenario (role: tune; issue 18 item 4): a person walking between buildings in a small town block,
# late morning, followed by the quadrotor model at 10 m.
#   Tests: occlusions by tall buildings (the line of sight from 10 m is cut by walls, not crowns), a full
#   occlusion in an arcade at about 20-30 s, the target smaller in the image from twice the default height,
#   and the 6-DoF quadrotor. Parameters may be tuned on its tuning seeds (21-40); seeds 1001-1020 stay
#   held out.
# Only what differs from the default scenario (default.yaml) is written; lists given here replace the
# default lists.
name: walker_buildings_quadrotor_10m
seed: 21
duration_s: 60
world:
  ground:
    texture: procedural
  random_trees:
    count: 8
    area_half_m: 50
  lighting:
    sun_azimuth_deg: 120
    sun_elevation_deg: 40
    sun: 0.65
    ambient: 0.45
    keyframes: []
  occluders:
    - {shape: box, n_m: 0, e_m: 20, base_m: 0, height_m: 4, length_m: 8, width_m: 3.5, walkable: true,
       color_rgb: [0.66, 0.6, 0.52]}
    - {shape: box, n_m: 14, e_m: 8, height_m: 9, length_m: 10, width_m: 7, color_rgb: [0.72, 0.66, 0.58]}
    - {shape: box, n_m: -14, e_m: 10, height_m: 7, length_m: 8, width_m: 8, yaw_deg: 10,
       color_rgb: [0.55, 0.55, 0.6]}
    - {shape: box, n_m: 16, e_m: -14, height_m: 12, length_m: 9, width_m: 9, color_rgb: [0.62, 0.5, 0.45]}
    - {shape: box, n_m: -18, e_m: -12, height_m: 6, length_m: 12, width_m: 6, yaw_deg: -20,
       color_rgb: [0.7, 0.7, 0.68]}
    - {shape: box, n_m: 2, e_m: 36, height_m: 10, length_m: 10, width_m: 10, color_rgb: [0.5, 0.45, 0.4]}
target:
  kind: person
  motion: random_waypoints
  random_waypoints:
    area_half_m: 30
    speed_min_m_s: 0.6
    speed_max_m_s: 1.8
    passes:
      - {t_s: 15, from_n_m: -7.5, from_e_m: 20, to_n_m: 7.5, to_e_m: 20, speed_m_s: 1.3}
vehicle:
  model: quadrotor
  initial:
    n_m: -8
    e_m: 0
    altitude_m: 10
gimbal:
  initial_pitch_deg: -50
