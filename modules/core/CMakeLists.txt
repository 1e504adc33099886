skytrack_add_module(NAME core
  SOURCES
    src/result.cpp
    src/params.cpp
    src/geometry.cpp
    src/camera.cpp
    src/random.cpp
    src/logging.cpp
  PUBLIC_DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog fmt::fmt opencv_core
)

skytrack_add_test(NAME core_test
  SOURCES test/params_test.cpp test/camera_test.cpp test/geometry_test.cpp test/random_test.cpp
  DEPS skytrack::core)
