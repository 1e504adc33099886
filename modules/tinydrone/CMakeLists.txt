# skytrack::tinydrone: the tiny-drone tracking framework of seed 004 (Son et al. 2021) and its
# combinations with the project's trackers.
skytrack_add_module(NAME tinydrone
  SOURCES
    src/kalman_predictor.cpp
    src/optical_flow_tracker.cpp
    src/histogram_tracker.cpp
    src/refinement.cpp
    src/tinydrone_tracker.cpp
    src/consensus.cpp
    src/tinydrone_kcf_tracker.cpp
  PUBLIC_DEPS skytrack::vision Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_video
)

skytrack_add_test(NAME tinydrone_test
  SOURCES
    test/synthetic_sequence.cpp
    test/kalman_predictor_test.cpp
    test/refinement_test.cpp
    test/optical_flow_tracker_test.cpp
    test/histogram_tracker_test.cpp
    test/tinydrone_tracker_test.cpp
    test/consensus_test.cpp
    test/tinydrone_kcf_tracker_test.cpp
    test/small_target_test.cpp
  DEPS skytrack::tinydrone opencv_imgproc)
if(TARGET tinydrone_test)
  # The small-target scene of issue 18 item 7 is shared with the vision tests.
  target_include_directories(tinydrone_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../vision/test)
endif()

skytrack_add_benchmark(NAME tinydrone_bench
  SOURCES bench/tinydrone_bench.cpp test/synthetic_sequence.cpp
  DEPS skytrack::tinydrone opencv_imgproc)
