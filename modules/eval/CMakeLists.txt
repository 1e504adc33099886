skytrack_add_module(NAME eval
  SOURCES
    src/ground_truth.cpp
    src/sequence.cpp
    src/metrics.cpp
    src/runner.cpp
    src/report.cpp
    src/track_log.cpp
    src/track_run.cpp
    src/cross_validation.cpp
    src/cv_report.cpp
  PUBLIC_DEPS skytrack::core skytrack::vision skytrack::io opencv_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS opencv_imgcodecs nlohmann_json::nlohmann_json fmt::fmt
)

skytrack_add_test(NAME eval_test
  SOURCES
    test/ground_truth_test.cpp
    test/sequence_test.cpp
    test/metrics_test.cpp
    test/runner_test.cpp
    test/report_test.cpp
    test/track_log_test.cpp
    test/cross_validation_test.cpp
  DEPS skytrack::eval skytrack::io opencv_imgcodecs opencv_imgproc opencv_videoio nlohmann_json::nlohmann_json)
