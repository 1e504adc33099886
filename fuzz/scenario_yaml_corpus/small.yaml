name: s
duration_s: 10
target:
  kind: car
vehicle:
  model: quadrotor
