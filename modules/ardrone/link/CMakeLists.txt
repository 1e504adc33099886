# The AR.Drone 2.0 as an onboard::VehicleLink over UDP: the adapter edge of the pure protocol target
# (POSIX sockets here, nowhere else in modules/ardrone).
skytrack_add_module(NAME ardrone_link
  SOURCES src/udp.cpp src/tcp.cpp src/vehicle.cpp
  PUBLIC_DEPS skytrack::ardrone skytrack::onboard skytrack::core
)

find_package(nlohmann_json REQUIRED)
skytrack_add_test(NAME ardrone_link_test
  SOURCES test/vehicle_test.cpp test/client_peer_test.cpp test/tcp_test.cpp
  DEPS skytrack::ardrone_link nlohmann_json::nlohmann_json)
