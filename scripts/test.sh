#!/usr/bin/env bash
# The README's test command: installs dependencies, builds everything, runs every test with CTest; then
# the same for the portable preset (only the plain C++ vector paths, as on the aarch64 companion); then
# the libFuzzer targets, briefly.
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
# Every fuzz target: its seed corpus replayed, then 20 s of fuzzing (issue 17 item 2).
start=$(date +%s)
scripts/fuzz.sh all 20
echo "test: fuzzing took $(( $(date +%s) - start )) s"
