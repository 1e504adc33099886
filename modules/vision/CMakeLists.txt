skytrack_add_module(NAME vision
  SOURCES
    src/tracker.cpp
    src/opencv_trackers.cpp
  PUBLIC_DEPS skytrack::core opencv_core opencv_imgproc
  PRIVATE_DEPS opencv_tracking opencv_video
)

skytrack_add_test(NAME vision_test
  SOURCES test/tracker_registry_test.cpp
  DEPS skytrack::vision)
