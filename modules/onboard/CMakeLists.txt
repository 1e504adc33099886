# The onboard runner and the seam every vehicle and camera plugs into (CameraSource, VehicleLink, Timeline),
# with the adapters that need nothing but the pipeline: recorded or live video (io::FrameSource) and a
# kinematic stand-in vehicle. The simulator's adapters live in closed_loop, MAVLink's in link.
skytrack_add_module(NAME onboard
  SOURCES
    src/runner.cpp
    src/timeline.cpp
    src/kinematic_vehicle.cpp
    src/replay.cpp
    src/csv_log.cpp
    src/live_camera.cpp
  PUBLIC_DEPS skytrack::core skytrack::pipeline skytrack::io opencv_core Threads::Threads
)

skytrack_add_test(NAME onboard_test
  SOURCES
    test/runner_test.cpp
    test/kinematic_vehicle_test.cpp
    test/replay_test.cpp
    test/live_camera_test.cpp
  DEPS skytrack::onboard opencv_imgproc opencv_imgcodecs)
