# MAVLink 2 codec. The message code is generated at build time by our generator (generator/mavgen.py,
# Python 3's standard library) from the official definitions vendored in third_party/mavlink/.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(nlohmann_json REQUIRED)

set(MAVLINK_XML_DIR ${PROJECT_SOURCE_DIR}/third_party/mavlink)
set(MAVLINK_FILES minimal standard common ardupilotmega uAvionix icarous loweheiser cubepilot csAirLink)
set(MAVLINK_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(MAVLINK_XML "")
set(MAVLINK_GEN_SOURCES ${MAVLINK_GEN_DIR}/skytrack_mavlink_files.cpp)
set(MAVLINK_GEN_HEADERS "")
foreach(f IN LISTS MAVLINK_FILES)
  list(APPEND MAVLINK_XML ${MAVLINK_XML_DIR}/${f}.xml)
  list(APPEND MAVLINK_GEN_SOURCES ${MAVLINK_GEN_DIR}/${f}.cpp)
  list(APPEND MAVLINK_GEN_HEADERS ${MAVLINK_GEN_DIR}/skytrack/mavlink/gen/${f}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${MAVLINK_GEN_SOURCES} ${MAVLINK_GEN_HEADERS}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/generator/mavgen.py --out ${MAVLINK_GEN_DIR} ${MAVLINK_XML}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/generator/mavgen.py ${MAVLINK_XML}
  COMMENT "Generating the MAVLink message code from third_party/mavlink"
  VERBATIM)

skytrack_add_module(NAME mavlink
  SOURCES src/codec.cpp src/fields_json.cpp src/transport.cpp src/tlog.cpp ${MAVLINK_GEN_SOURCES}
  PUBLIC_DEPS skytrack::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::SODIUM
)
target_include_directories(skytrack_mavlink PUBLIC ${MAVLINK_GEN_DIR})

skytrack_add_test(NAME mavlink_test
  SOURCES test/codec_test.cpp test/transport_test.cpp test/peer_test.cpp test/tlog_test.cpp
  DEPS skytrack::mavlink skytrack::io)

skytrack_add_benchmark(NAME mavlink_bench
  SOURCES bench/mavlink_bench.cpp
  DEPS skytrack::mavlink)
