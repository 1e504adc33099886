skytrack_add_module(NAME sim
  SOURCES
    src/lti.cpp
    src/vehicle.cpp
    src/quadrotor.cpp
    src/ardrone.cpp
    src/gimbal.cpp
  PUBLIC_DEPS skytrack::core opencv_core
)

skytrack_add_test(NAME sim_vehicle_test
  SOURCES test/lti_test.cpp test/vehicle_test.cpp test/gimbal_test.cpp
  DEPS skytrack::sim)
