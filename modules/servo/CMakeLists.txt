# Seed 003's visual servoing laws and its image-delay measurement (issue 14): pure functions, core only.
skytrack_add_module(NAME servo
  SOURCES
    src/visual_servo.cpp
    src/delay_estimation.cpp
  PUBLIC_DEPS skytrack::core Eigen3::Eigen
)

skytrack_add_test(NAME servo_test
  SOURCES
    test/visual_servo_test.cpp
    test/delay_estimation_test.cpp
  DEPS skytrack::servo)
