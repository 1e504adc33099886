skytrack_add_module(NAME detection
  SOURCES
    src/components.cpp
    src/corners.cpp
    src/motion_detector.cpp
  PUBLIC_DEPS skytrack::core opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_video opencv_calib3d
)

# The corner spacing test compares float distances with OpenCV's (built without FMA): no contraction.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/corners.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()

skytrack_add_test(NAME detection_test
  SOURCES test/motion_detector_test.cpp test/components_test.cpp test/corners_test.cpp
  DEPS skytrack::detection opencv_imgproc)

skytrack_add_benchmark(NAME detection_bench
  SOURCES bench/detection_bench.cpp
  DEPS skytrack::detection opencv_imgproc)
