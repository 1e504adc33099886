# Suite scenario (role: report; issue 18 item 4): a person running at 2-3 m/s across an open field at
# noon (no trees, no buildings), followed by the seed 000 point mass at 10 m.
#   Tests: following alone, with nothing to hide the target: a small target (about 25 px tall from 10 m)
#   that changes direction fast, under a high sun with hard contrast. Any lost frame here is the tracker's
#   or the follower's fault, never an occluder's: the baseline of the suite.
# Only what differs from the default scenario (default.yaml) is written; lists given here replace the
# default lists.
name: runner_open_field_10m
seed: 1001
duration_s: 60
world:
  ground:
    texture: procedural
  random_trees:
    count: 0
  lighting:
    sun_azimuth_deg: 170
    sun_elevation_deg: 70
    sun: 0.75
    ambient: 0.4
    keyframes: []
  occluders: []
target:
  kind: person
  motion: random_waypoints
  random_waypoints:
    area_half_m: 40
    leg_min_m: 8
    leg_max_m: 30
    speed_min_m_s: 2
    speed_max_m_s: 3
    accel_min_m_s2: 0.5
    accel_max_m_s2: 1.5
    turn_rate_max_deg_s: 120
    pause_probability: 0.05
    passes: []
  appearance:
    primary_rgb: [0.9, 0.75, 0.1]
    secondary_rgb: [0.15, 0.15, 0.2]
vehicle:
  model: point_mass
  initial:
    n_m: -8
    e_m: 0
    altitude_m: 10
gimbal:
  initial_pitch_deg: -50
