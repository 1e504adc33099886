# Suite scenario (role: report; issue 18 item 4): a small drone (0.5 m across) flying low, 2.5 m over a
# lake at dusk, followed by the AR.Drone 2.0 model of seed 003 (Pereira) at 6 m.
#   Tests: a tiny target (about 20-30 px) in front of a moving, textured background (ripples and glints)
#   in dim, noisy light (the auto exposure runs at high gain): the issue's "small target in front of
#   textured background" failure pattern, in the closed loop; a target above the ground (the geolocation
#   uses its height); a slow vehicle with a delay (3 m/s, 4 samples of 65 ms). A few mooring posts and a
#   boathouse give partial and full occlusions.
# Only what differs from the default scenario (default.yaml) is written; lists given here replace the
# default lists.
name: drone_water_dusk
seed: 1001
duration_s: 60
world:
  ground:
    texture: water
  random_trees:
    count: 0
  lighting:
    sun_azimuth_deg: 290
    sun_elevation_deg: 4
    sun: 0.35
    ambient: 0.28
    sky_rgb: [0.8, 0.55, 0.45]
    keyframes: []
  occluders:
    - {shape: box, n_m: 0, e_m: 22, base_m: 0, height_m: 4.5, length_m: 6, width_m: 4, walkable: true,
       color_rgb: [0.5, 0.36, 0.26]}
    - {shape: cylinder, n_m: 8, e_m: 8, height_m: 3.5, radius_m: 0.25, color_rgb: [0.4, 0.32, 0.25]}
    - {shape: cylinder, n_m: -8, e_m: 14, height_m: 3.5, radius_m: 0.25, color_rgb: [0.4, 0.32, 0.25]}
    - {shape: cylinder, n_m: 12, e_m: -10, height_m: 3.5, radius_m: 0.25, color_rgb: [0.4, 0.32, 0.25]}
target:
  kind: drone
  motion: random_waypoints
  altitude_m: 2.5
  random_waypoints:
    area_half_m: 30
    leg_min_m: 6
    leg_max_m: 20
    speed_min_m_s: 0.8
    speed_max_m_s: 2.5
    accel_min_m_s2: 0.3
    accel_max_m_s2: 1.0
    turn_rate_max_deg_s: 90
    pause_probability: 0.2
    pause_min_s: 1
    pause_max_s: 3
    passes:
      - {t_s: 20, from_n_m: -5, from_e_m: 22, to_n_m: 5, to_e_m: 22, speed_m_s: 1.2}
  appearance:
    primary_rgb: [0.22, 0.22, 0.24]
    secondary_rgb: [0.8, 0.25, 0.15]
    scale: 1
vehicle:
  model: ardrone_pereira
  initial:
    n_m: -6
    e_m: 0
    altitude_m: 6
gimbal:
  initial_pitch_deg: -30
