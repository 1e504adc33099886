# Adapter target: the onboard pipeline driven by the lockstep simulator (skytrack::sim).
skytrack_add_module(NAME closed_loop
  SOURCES
    src/metrics.cpp
    src/closed_loop.cpp
    src/lockstep.cpp
    src/report.cpp
    src/suite.cpp
  PUBLIC_DEPS skytrack::pipeline skytrack::onboard skytrack::sim opencv_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS skytrack::io opencv_imgproc opencv_imgcodecs yaml-cpp
)

skytrack_add_test(NAME closed_loop_metrics_test
  SOURCES test/metrics_test.cpp
  DEPS skytrack::closed_loop)

skytrack_add_test(NAME closed_loop_test
  SOURCES test/closed_loop_test.cpp test/false_lock_test.cpp
  DEPS skytrack::closed_loop skytrack::vision)

skytrack_add_test(NAME closed_loop_suite_test
  SOURCES test/suite_test.cpp
  DEPS skytrack::closed_loop yaml-cpp)
