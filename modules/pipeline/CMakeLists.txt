# The onboard pipeline (pure): tracker -> geolocation -> IMM-EKF -> gimbal, strategy and following control.
skytrack_add_module(NAME pipeline
  SOURCES
    src/false_lock_monitor.cpp
    src/nav_filter.cpp
    src/pipeline.cpp
  PUBLIC_DEPS skytrack::core skytrack::estimation skytrack::control skytrack::vision opencv_core
)

skytrack_add_test(NAME pipeline_test
  SOURCES
    test/false_lock_monitor_test.cpp
    test/nav_filter_test.cpp
    test/pipeline_test.cpp
  DEPS skytrack::pipeline)

# The simulator adapter: the closed loop with the camera in the loop, and its metrics.
add_subdirectory(closed_loop)
