# The scenario suite of issue 18 item 4: `skytrack sim --suite` (default manifest) runs every scenario x
# seed below and writes one table (closed_loop/suite.hpp documents the format and its checks).
#
# Roles ("tune on one set, report on another", docs/BENCHMARKS.md):
#   tune    parameters may be tuned on tune_seeds; heldout_seeds are never tuned on and only measure.
#           The default scenario keeps the project's seed sets: 21-40 development (tuning) seeds,
#           1001-1020 held out (seeds 1-20 are the historical tuning seeds and are not listed).
#   report  no parameter may ever be tuned on the scenario; its seeds only measure.
# Four of the seven scenarios are report scenarios. Each scenario file's header says what it tests.
# A new parameter set is judged on the held-out and report rows ("all never tuned" in the table).
name: issue18
scenarios:
  - name: default
    scenario: default.yaml
    role: tune
    tune_seeds: {first: 21, count: 20}
    heldout_seeds: {first: 1001, count: 20}
  - name: walker_snow_clouds_ardrone
    scenario: walker_snow_clouds_ardrone.yaml
    role: tune
    tune_seeds: {first: 21, count: 20}
    heldout_seeds: {first: 1001, count: 20}
  - name: walker_buildings_quadrotor_10m
    scenario: walker_buildings_quadrotor_10m.yaml
    role: tune
    tune_seeds: {first: 21, count: 20}
    heldout_seeds: {first: 1001, count: 20}
  - name: runner_trees_low_sun
    scenario: runner_trees_low_sun.yaml
    role: report
    seeds: {first: 1001, count: 20}
  - name: car_asphalt_quadrotor_10m
    scenario: car_asphalt_quadrotor_10m.yaml
    role: report
    seeds: {first: 1001, count: 20}
  - name: drone_water_dusk
    scenario: drone_water_dusk.yaml
    role: report
    seeds: {first: 1001, count: 20}
  - name: runner_open_field_10m
    scenario: runner_open_field_10m.yaml
    role: report
    seeds: {first: 1001, count: 20}
