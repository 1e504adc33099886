#!/usr/bin/env bash
# The README's test command: installs dependencies, builds everything, runs every test with CTest; then
# the same for the portable preset (only the plain C++ vector paths, as on the aarch64 companion); then
# the unit tests under ASan + UBSan; then the libFuzzer targets, briefly.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/install-peers.sh
scripts/build.sh
ctest --preset release
start=$(date +%s)
PRESET=portable scripts/build.sh
echo "test: the portable build took $(( $(date +%s) - start )) s"
ctest --preset portable
# Unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (preset `asan`, GCC, -O1 -g, assertions on;
# leaks, memory errors and UB fail the test; cmake/lsan.supp holds the third-party leaks). In CI, the
# modules that read outside input or run threads (loaders and parsers, MAVLink, AR.Drone, video, the
# onboard runner and its live camera, the ground-truth formats): a whole-tree sanitizer build does not fit
# CI's time on two cores. SKYTRACK_ASAN_TESTS=all builds and runs every unit test (tests labelled
# `realtime` and the binary's end-to-end tests never run under it: the preset builds no apps).
start=$(date +%s)
asan_tests="${SKYTRACK_ASAN_TESTS:-core_test io_test eval_test mavlink_test autopilot_test ardrone_test ardrone_link_test ardrone_video_test video_test onboard_test}"
if [ "$asan_tests" = all ]; then
  PRESET=asan scripts/build.sh
  ctest --preset asan
else
  # shellcheck disable=SC2086
  PRESET=asan scripts/build.sh $asan_tests
  ctest --preset asan -E '_NOT_BUILT$'  # the others' executables are not built (CTest's placeholders)
fi
echo "test: the asan build and tests took $(( $(date +%s) - start )) s"
# Every fuzz target: its seed corpus replayed (a failing seed input fails the tests), then 20 s of
# fuzzing whose new findings are printed and kept, not failed on (issue 17 item 2; scripts/fuzz.sh).
start=$(date +%s)
FUZZ_NEW_FINDINGS_FAIL=0 scripts/fuzz.sh all 20
echo "test: fuzzing took $(( $(date +%s) - start )) s"
