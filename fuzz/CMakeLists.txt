# libFuzzer targets, one per parser of outside input (issue 17 item 2). scripts/fuzz.sh builds and runs
# them; each has a small seed corpus of real inputs in <name>_corpus/.
skytrack_add_fuzzer(NAME mavlink_parser SOURCES mavlink_parser_fuzz.cpp DEPS skytrack::mavlink)

# The parsers alone, compiled with the target rather than through their whole modules, so that the
# fuzz build does not compile the trackers and the renderer with clang and ASan.
skytrack_add_fuzzer(NAME ground_truth
  SOURCES ground_truth_fuzz.cpp ${PROJECT_SOURCE_DIR}/modules/eval/src/ground_truth.cpp
  DEPS skytrack::core opencv_core nlohmann_json::nlohmann_json)
target_include_directories(fuzz_ground_truth PRIVATE ${PROJECT_SOURCE_DIR}/modules/eval/include)

skytrack_add_fuzzer(NAME scenario_yaml
  SOURCES scenario_yaml_fuzz.cpp ${PROJECT_SOURCE_DIR}/modules/sim/src/scenario.cpp
  DEPS skytrack::core yaml-cpp)
target_include_directories(fuzz_scenario_yaml PRIVATE ${PROJECT_SOURCE_DIR}/modules/sim/include)

skytrack_add_fuzzer(NAME camera_calibration SOURCES camera_calibration_fuzz.cpp DEPS skytrack::core)

# The AR.Drone 2.0 protocol parsers (issue 14 item 3): navdata datagrams, the PaVE video stream, AT
# command datagrams. Their seed corpora are made with our own encoders (not cut from ar-drone's captures).
skytrack_add_fuzzer(NAME ardrone_navdata SOURCES ardrone_navdata_fuzz.cpp DEPS skytrack::ardrone)
skytrack_add_fuzzer(NAME ardrone_pave SOURCES ardrone_pave_fuzz.cpp DEPS skytrack::ardrone)
skytrack_add_fuzzer(NAME ardrone_at SOURCES ardrone_at_fuzz.cpp DEPS skytrack::ardrone)

get_property(fuzzers GLOBAL PROPERTY SKYTRACK_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers})
