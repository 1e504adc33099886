# The simulator as a MAVLink vehicle (software in the loop): sim::Simulator in real time behind
# autopilot::VehicleEmulator on a real transport, its camera to a frame sink (H.264 RTP in the app).
skytrack_add_module(NAME sitl
  SOURCES src/sitl.cpp src/two_process.cpp
  PUBLIC_DEPS skytrack::closed_loop skytrack::autopilot skytrack::mavlink skytrack::sim
)

skytrack_add_test(NAME sitl_test
  SOURCES test/sitl_test.cpp
  DEPS skytrack::sitl)
