skytrack_add_module(NAME vision
  SOURCES
    src/tracker.cpp
    src/opencv_trackers.cpp
    src/fhog.cpp
    src/fft.cpp
    src/patch.cpp
    src/scale_filter.cpp
    src/colour_model.cpp
    src/kcf_tracker.cpp
  PUBLIC_DEPS skytrack::core skytrack::detection opencv_core opencv_imgproc
  PRIVATE_DEPS opencv_tracking opencv_video
)

# fHOG's per-pixel square roots vectorise only without errno (their arguments are sums of squares);
# without FMA contraction its AVX2 and SSE2 versions give the same bits.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/fhog.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
  set_source_files_properties(src/scale_filter.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()

skytrack_add_test(NAME vision_test
  SOURCES test/tracker_registry_test.cpp
  DEPS skytrack::vision)

skytrack_add_test(NAME kcf_test
  SOURCES
    test/fhog_test.cpp
    test/scale_filter_test.cpp
    test/fft_test.cpp
    test/patch_test.cpp
    test/colour_model_test.cpp
    test/kcf_tracker_test.cpp
  DEPS skytrack::vision opencv_imgproc opencv_imgcodecs)
