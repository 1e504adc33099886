# The KCF variants (named parameter sets, config/*.yaml) are embedded into the library: each file's
# text becomes a raw string literal of a generated source, so that a build from a fresh clone finds
# them wherever it runs. Editing a file re-runs the configure step.
set(SKYTRACK_KCF_VARIANT_FILES
  config/kcf.yaml
  config/kcf-onboard.yaml
  config/kcf-no-evidence.yaml
  config/kcf-paper.yaml
  config/kcf-robust.yaml)
set(SKYTRACK_KCF_VARIANT_TEXTS "")
foreach(file IN LISTS SKYTRACK_KCF_VARIANT_FILES)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${file} text)
  string(FIND "${text}" ")skytrack_yaml\"" delimiter_at)
  if(NOT delimiter_at EQUAL -1)
    message(FATAL_ERROR "${file} contains the raw-string delimiter )skytrack_yaml\"")
  endif()
  string(APPEND SKYTRACK_KCF_VARIANT_TEXTS "      R\"skytrack_yaml(${text})skytrack_yaml\",\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
endforeach()
configure_file(src/kcf_variants_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/kcf_variants_data.cpp @ONLY)

skytrack_add_module(NAME vision
  SOURCES
    src/tracker.cpp
    src/opencv_trackers.cpp
    src/fhog.cpp
    src/fft.cpp
    src/patch.cpp
    src/scale_filter.cpp
    src/colour_model.cpp
    src/kcf_params.cpp
    src/correlation_filter.cpp
    src/loss_monitor.cpp
    src/appearance_verifier.cpp
    src/redetector.cpp
    src/kcf_variants.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/generated/kcf_variants_data.cpp
    src/kcf_tracker.cpp
    src/colour_blob_tracker.cpp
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
    test/scale_filter_test.cpp
    test/correlation_filter_test.cpp
    test/loss_monitor_test.cpp
    test/redetector_test.cpp
    test/kcf_tracker_test.cpp
    test/small_target_test.cpp
    test/appearance_verifier_test.cpp
  DEPS skytrack::vision opencv_imgproc opencv_imgcodecs)

# Seed 003's colour-segmentation tracker (issue 14 item 1).
skytrack_add_test(NAME colour_blob_test
  SOURCES test/colour_blob_tracker_test.cpp
  DEPS skytrack::vision opencv_imgproc)

skytrack_add_benchmark(NAME colour_blob_bench
  SOURCES bench/colour_blob_bench.cpp
  DEPS skytrack::vision opencv_imgproc)
