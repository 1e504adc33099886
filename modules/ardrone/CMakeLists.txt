# The AR.Drone 2.0 protocol (SDK 2.0): AT commands (UDP 5556), navdata (UDP 5554), PaVE video framing
# (TCP 5555). Pure code: no sockets, no threads.
skytrack_add_module(NAME ardrone
  SOURCES src/at.cpp src/navdata.cpp src/pave.cpp
  PUBLIC_DEPS skytrack::core
)

find_package(nlohmann_json REQUIRED)
skytrack_add_test(NAME ardrone_test
  SOURCES test/at_test.cpp test/navdata_test.cpp test/pave_test.cpp test/peer_test.cpp
  DEPS skytrack::ardrone nlohmann_json::nlohmann_json)
add_subdirectory(link)
add_subdirectory(video)
