skytrack_add_module(NAME core
  SOURCES
    src/result.cpp
    src/params.cpp
    src/geometry.cpp
    src/camera.cpp
    src/random.cpp
    src/logging.cpp
    src/simd.cpp
  PUBLIC_DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog fmt::fmt opencv_core
)
# Every module sees the same choice (skytrack/core/simd.hpp keys its SKYTRACK_SIMD_X86 on it).
if(SKYTRACK_PORTABLE)
  target_compile_definitions(skytrack_core PUBLIC SKYTRACK_PORTABLE=1)
endif()

skytrack_add_test(NAME core_test
  SOURCES test/params_test.cpp test/camera_test.cpp test/geometry_test.cpp test/random_test.cpp test/simd_test.cpp test/result_test.cpp
  DEPS skytrack::core)
