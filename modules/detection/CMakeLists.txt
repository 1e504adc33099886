skytrack_add_module(NAME detection
  SOURCES
    src/components.cpp
    src/motion_detector.cpp
  PUBLIC_DEPS skytrack::core opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_video opencv_calib3d
)

skytrack_add_test(NAME detection_test
  SOURCES test/motion_detector_test.cpp test/components_test.cpp
  DEPS skytrack::detection opencv_imgproc)

skytrack_add_benchmark(NAME detection_bench
  SOURCES bench/detection_bench.cpp
  DEPS skytrack::detection opencv_imgproc)
