# libFuzzer targets, one per parser of outside input (issue 17 item 2). scripts/fuzz.sh builds and runs
# them; each has a small seed corpus of real inputs in <name>_corpus/.
skytrack_add_fuzzer(NAME mavlink_parser SOURCES mavlink_parser_fuzz.cpp DEPS skytrack::mavlink)

get_property(fuzzers GLOBAL PROPERTY SKYTRACK_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers})
