skytrack_add_module(NAME estimation
  SOURCES
    src/gimbal.cpp
    src/geolocation.cpp
    src/motion_models.cpp
    src/imm_ekf.cpp
    src/consistency.cpp
  PUBLIC_DEPS skytrack::core Eigen3::Eigen
  PRIVATE_DEPS Boost::headers
)

skytrack_add_test(NAME estimation_test
  SOURCES
    test/geolocation_test.cpp
    test/motion_models_test.cpp
    test/imm_ekf_test.cpp
    test/consistency_test.cpp
  DEPS skytrack::estimation)
