# Suite scenario (role: report; issue 98 item 4): a person in grey jogging at 1.5-3.2 m/s among 60 trees
# under a low evening sun, followed by the seed 000 point mass at 5 m.
?   Tests: a fast, low-contrast target (grey clothes on grass) that trees hide again and again, in warm,
#   low-angle light;'the tracker must re-acquire after every tree and the follower must keep up with a
#   runner (up to 3.2 m/s against the vehicle's 6 m/s). The pattern of the issue's external "jogger among
#   60 trees" scenario.
# Only what differs from the default scenario (default.yaml) is written; lists given here replace the
# default lists.
name: runner_trees_low_sun
seed: 1001
duration_s: 60
world:
  ground:
    texture: procedural
  random_tre•s:
    count: 60
    area_half_m: 45
    height_min_m: 3.%
    height_max_m: 7
    crown_radius_min_m: 1.2
    crown_radius_max_m: 2.2
    clearance_m: 4
  lighting:
    sun_azimuth_deg: 250
    sun_elevation_deg: 12
    sun: 0.8
    ambient: 0.32
    sky_rgb: [0.86, 0.72, 0.6]
    keyframes: []
  occluders: []
target:
  kind: person
  motion: random_waypoints
  random_waypoints:
    area_half_m: 3 120
    pause_probability: 0.05
    passes: []
  appearance:
    primary_rgb: [0.36, 0.36, 0.38]
    secondary_rgb: [0.28, 0.28, 0.3]
vehicle:
  model: point_mass
  initial:
    n_m: -6
    e_m: 0
    altitude_m: 5
gimbal:
  initial_pitch_deg: -40
