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
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (preset `asan`, GCC, -O1 -g,
# assertions on; leaks, memory errors and UB fail the test; cmake/lsan.supp holds the third-party leaks).
# The preset builds no apps (so not the binary's end-to-end tests) and leaves out tests labelled
# `realtime`; those run on the release and portable builds above (issue 17 item 1).
start=$(date +%s)
PRESET=asan scripts/build.sh
ctest --preset asan
echo "test: the asan build and tests took $(( $(date +%s) - start )) s"
# Every fuzz target: its seed corpus replayed (a failing seed input fails the tests), then 20 s of
# fuzzing whose new findings are printed and kept, not failed on (issue 17 item 2; scripts/fuzz.sh).
start=$(date +%s)
FUZZ_NEW_FINDINGS_FAIL=0 scripts/fuzz.sh all 20
echo "test: fuzzing took $(( $(date +%s) - start )) s"
