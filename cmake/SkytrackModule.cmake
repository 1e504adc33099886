# Helpers that give every module the same shape: one folder, one target with a
# skytrack:: alias, public headers under include/, tests beside the sources.

function(skytrack_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-deprecated-enum-enum-conversion)
endfunction()

# skytrack_add_module(NAME name SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
function(skytrack_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(skytrack_${M_NAME} ${M_SOURCES})
  add_library(skytrack::${M_NAME} ALIAS skytrack_${M_NAME})
  target_include_directories(skytrack_${M_NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(skytrack_${M_NAME} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  skytrack_target_defaults(skytrack_${M_NAME})
endfunction()

# skytrack_add_test(NAME name SOURCES ... DEPS ... [LABEL label]): one gtest executable discovered by
# CTest. Tests get SKYTRACK_SOURCE_DIR so they can find fixtures and ../shared/datasets. LABEL is a CTest
# label on each of its tests, which a test preset can leave out (`ctest -LE`): `realtime` for tests on
# wall-clock time or two processes (the `asan` preset leaves them out; docs/BENCHMARKS.md "Sanitizers").
function(skytrack_add_test)
  if(NOT SKYTRACK_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "NAME;LABEL" "SOURCES;DEPS" ${ARGN})
  set(label_property)
  if(T_LABEL)
    set(label_property LABELS ${T_LABEL})
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${T_NAME} PRIVATE SKYTRACK_SOURCE_DIR="${SKYTRACK_SOURCE_DIR}")
  skytrack_target_defaults(${T_NAME})
  # LP_NUM_THREADS: Mesa's llvmpipe threads, which the renderer checks against RendererParams::threads
  # (libraries do not set the environment; the default 0 rasterises on the calling thread).
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "LP_NUM_THREADS=0"
                       ${label_property})
endfunction()

# skytrack_add_benchmark(NAME name SOURCES ... DEPS ...): a Google Benchmark executable (not a test).
function(skytrack_add_benchmark)
  if(NOT SKYTRACK_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(B "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_DEPS} benchmark::benchmark)
  target_compile_definitions(${B_NAME} PRIVATE SKYTRACK_SOURCE_DIR="${SKYTRACK_SOURCE_DIR}")
  skytrack_target_defaults(${B_NAME})
endfunction()

# skytrack_add_fuzzer(NAME name SOURCES ... DEPS ...): a libFuzzer executable fuzz_<name> with its seed
# corpus in fuzz/<name>_corpus (scripts/fuzz.sh runs it). Adding a target is this call and one source.
function(skytrack_add_fuzzer)
  cmake_parse_arguments(F "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(fuzz_${F_NAME} ${F_SOURCES})
  target_link_libraries(fuzz_${F_NAME} PRIVATE ${F_DEPS})
  target_link_options(fuzz_${F_NAME} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${F_NAME} PRIVATE SKYTRACK_SOURCE_DIR="${SKYTRACK_SOURCE_DIR}")
  skytrack_target_defaults(fuzz_${F_NAME})
  set_property(GLOBAL APPEND PROPERTY SKYTRACK_FUZZERS fuzz_${F_NAME})
endfunction()
