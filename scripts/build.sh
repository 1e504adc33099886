#!/usr/bin/env bash
# Configures and builds a preset (Ninja, optimised, tests included).
#   scripts/build.sh [TARGET...]            the release preset: everything, or only the named targets
#   PRESET=portable scripts/build.sh ...    another configure/build preset (CMakePresets.json)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${PRESET:-release}"
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake --preset "$preset" "${launcher[@]}" >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build --preset "$preset" "${targets[@]}" -- -j"$(nproc)"
