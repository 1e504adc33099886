#!/usr/bin/env bash
# The README's test command: installs dependencies, builds everything, runs every test with CTest; then
# the same for the portable preset (only the plain C++ vector paths, as on the aarch64 companion).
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
