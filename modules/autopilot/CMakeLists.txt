# Flight controllers over MAVLink as onboard::VehicleLink adapters (PX4, ArduPilot).
skytrack_add_module(NAME autopilot
  SOURCES src/modes.cpp src/mavlink_vehicle.cpp src/vehicle_emulator.cpp
  PUBLIC_DEPS skytrack::onboard skytrack::mavlink skytrack::core
)

skytrack_add_test(NAME autopilot_test
  SOURCES test/mavlink_vehicle_test.cpp test/emulator_test.cpp test/stream_transport_test.cpp
  DEPS skytrack::autopilot)
