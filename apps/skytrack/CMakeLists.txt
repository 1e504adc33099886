add_executable(skytrack
  main.cpp
  tracker_registry.cpp
  track_command.cpp
  track_pipeline.cpp
  stop_signals.cpp
  overlay.cpp
  bench_command.cpp
  sim_command.cpp
  follow_command.cpp
  tlog_command.cpp
  cli_parse.cpp
  video_sources.cpp
  delay_command.cpp
)
target_link_libraries(skytrack PRIVATE skytrack::core skytrack::io skytrack::vision CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(skytrack PRIVATE skytrack::eval opencv_highgui opencv_imgproc)
target_link_libraries(skytrack PRIVATE skytrack::tinydrone)
target_link_libraries(skytrack PRIVATE skytrack::closed_loop skytrack::onboard skytrack::autopilot skytrack::sitl skytrack::mavlink skytrack::video skytrack::servo)
target_compile_definitions(skytrack PRIVATE SKYTRACK_SOURCE_DIR="${SKYTRACK_SOURCE_DIR}")
skytrack_target_defaults(skytrack)

add_subdirectory(test)
