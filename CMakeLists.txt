cmake_minimum_required(VERSION 3.25)
project(skytrack VERSION 0.1.0 LANGUAGES CXX)

# Per-target settings only: no global compile flags (see docs/ARCHITECTURE.md).
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
option(SKYTRACK_BUILD_TESTS "Build the unit tests" ON)
option(SKYTRACK_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
# The apps (the skytrack binary) and their end-to-end tests; the `asan` preset builds only the modules
# and their unit tests (the end-to-end tests run on the release and portable builds).
option(SKYTRACK_BUILD_APPS "Build the apps and their tests" ON)
# Only the portable (plain C++) versions of the vector loops: no x86 intrinsics, no target attributes, so
# the code compiles for generic x86-64 and for aarch64 (skytrack/core/simd.hpp; the `portable` preset).
option(SKYTRACK_PORTABLE "Build only the portable vector paths (no intrinsics or target attributes)" OFF)
# libFuzzer targets (fuzz/, the `fuzz` preset: clang with -fsanitize=fuzzer-no-link,address,undefined).
option(SKYTRACK_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SkytrackModule)

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui video tracking features2d calib3d)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Math (libboost-math-dev)
find_package(Threads REQUIRED)

if(SKYTRACK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(SKYTRACK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Where the project's source tree is, for tests that read fixtures and ../shared.
set(SKYTRACK_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(modules)
if(SKYTRACK_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(SKYTRACK_FUZZ)
  add_subdirectory(fuzz)
endif()
