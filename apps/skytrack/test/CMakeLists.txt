# End-to-end tests of the skytrack binary (run as a child process: exit codes, messages, output
# files) and unit tests of the app's overlay drawing.
if(NOT SKYTRACK_BUILD_TESTS)
  return()
endif()

skytrack_add_test(NAME skytrack_cli_test
  SOURCES cli_test.cpp
  DEPS opencv_imgcodecs opencv_imgproc opencv_videoio nlohmann_json::nlohmann_json)
target_compile_definitions(skytrack_cli_test PRIVATE SKYTRACK_BIN="$<TARGET_FILE:skytrack>")
add_dependencies(skytrack_cli_test skytrack)

skytrack_add_test(NAME skytrack_overlay_test
  SOURCES overlay_test.cpp ../overlay.cpp
  DEPS skytrack::vision opencv_imgproc)
target_include_directories(skytrack_overlay_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)

skytrack_add_test(NAME skytrack_sim_cli_test
  SOURCES sim_cli_test.cpp
  DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(skytrack_sim_cli_test PRIVATE SKYTRACK_BIN="$<TARGET_FILE:skytrack>")
add_dependencies(skytrack_sim_cli_test skytrack)

skytrack_add_test(NAME skytrack_bench_cli_test
  SOURCES bench_cli_test.cpp
  DEPS opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
target_compile_definitions(skytrack_bench_cli_test PRIVATE SKYTRACK_BIN="$<TARGET_FILE:skytrack>")
add_dependencies(skytrack_bench_cli_test skytrack)

# Two processes over MAVLink and RTP on loopback in real time (about 25 s each, FLY 70 s): serial, so that
# the CPU they need is their own. KILL: the vehicle's failsafe holds it; TERM: follow releases it to hold;
# FLY: 64 s of the default scenario with the target in view >= 98 % and every occlusion re-acquired.
foreach(sig KILL TERM FLY)
  add_test(NAME skytrack_two_process_${sig}_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_process_test.sh $<TARGET_FILE:skytrack> ${CMAKE_CURRENT_BINARY_DIR}/two_process_${sig} ${sig})
  set_tests_properties(skytrack_two_process_${sig}_test PROPERTIES RUN_SERIAL TRUE TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS realtime)
endforeach()

skytrack_add_test(NAME skytrack_follow_cli_test
  SOURCES follow_cli_test.cpp
  DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(skytrack_follow_cli_test PRIVATE SKYTRACK_BIN="$<TARGET_FILE:skytrack>")
add_dependencies(skytrack_follow_cli_test skytrack)
