#!/usr/bin/env bash
# The README's main job: installs dependencies, builds the skytrack app (only what it needs: no tests or
# benchmarks), and tracks the drone in the built-in fixture clip (CC0 Halmstad V_DRONE_001) with
# skytrack's KCF. Output goes to out/track/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh skytrack
out="${1:-out/track}"
build/release/apps/skytrack/skytrack track --output "$out"
echo "demo: annotated video, track.csv and summary.json are in $out/"
