# Suite scenario (role: tune; issue 18 item 4): a person in a dark jacket walking on snow among 30 dark
# conifers while clouds pass (three dimming spells), followed by the AR.Drone model of seed 001 (Huang)
# at 5 m.
#   Tests: a bright, low-texture ground that drives the auto exposure down, light that changes three
#   times in a minute, a full occlusion in a covered passage at about 20-30 s, and an identified AR.Drone
#   velocity response instead of the point mass. Parameters may be tuned on its tuning seeds (21-40);
#   seeds 1001-1020 stay held out.
# Only what differs from the default scenario (default.yaml) is written; lists given here replace the
# default lists.
name: walker_snow_clouds_ardrone
seed: 21
duration_s: 60
world:
  ground:
    texture: snow
  random_trees:
    count: 30
    area_half_m: 50
    height_min_m: 4
    height_max_m: 8
    crown_radius_min_m: 0.8
    crown_radius_max_m: 1.6
  lighting:
    sun_azimuth_deg: 160
    sun_elevation_deg: 25
    sun: 0.6
    ambient: 0.5
    sky_rgb: [0.75, 0.78, 0.82]
    keyframes:
      - {t_s: 0, sun_scale: 1, ambient_scale: 1}
      - {t_s: 8, sun_scale: 1, ambient_scale: 1}
      - {t_s: 11, sun_scale: 0.3, ambient_scale: 0.75}
      - {t_s: 18, sun_scale: 0.3, ambient_scale: 0.75}
      - {t_s: 21, sun_scale: 1, ambient_scale: 1}
      - {t_s: 33, sun_scale: 1, ambient_scale: 1}
      - {t_s: 35, sun_scale: 0.2, ambient_scale: 0.7}
      - {t_s: 44, sun_scale: 0.2, ambient_scale: 0.7}
      - {t_s: 47, sun_scale: 0.9, ambient_scale: 1}
      - {t_s: 52, sun_scale: 0.4, ambient_scale: 0.8}
      - {t_s: 60, sun_scale: 0.4, ambient_scale: 0.8}
  occluders:
    - {shape: box, n_m: 0, e_m: 18, base_m: 0, height_m: 3, length_m: 7, width_m: 3.2, walkable: true,
       color_rgb: [0.5, 0.42, 0.36]}
    - {shape: box, n_m: -22, e_m: -18, height_m: 5, length_m: 9, width_m: 7, yaw_deg: 15,
       color_rgb: [0.6, 0.3, 0.25]}
target:
  kind: person
  motion: random_waypoints
  random_waypoints:
    area_half_m: 30
    speed_min_m_s: 0.6
    speed_max_m_s: 1.6
    passes:
      - {t_s: 15, from_n_m: -6.5, from_e_m: 18, to_n_m: 6.5, to_e_m: 18, speed_m_s: 1.3}
  appearance:
    primary_rgb: [0.12, 0.2, 0.45]
    secondary_rgb: [0.1, 0.1, 0.12]
vehicle:
  model: ardrone_huang
  initial:
    n_m: -6
    e_m: 0
    altitude_m: 5
gimbal:
  initial_pitch_deg: -40
