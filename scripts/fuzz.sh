#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`: clang 14, ASan + UBSan) and, for each target (or the one
# named), replays its seed corpus (fuzz/<name>_corpus) and fuzzes it for SECONDS (default 20).
# An input that runs over 10 s counts as a hang. New inputs go to build/fuzz/corpus/<name> (not the
# tree); a crash or hang leaves its input in
# build/fuzz/crashes/<name> and the script fails. Add a crash input to the tree's corpus once fixed.
# The mutations start from a fixed seed (FUZZ_SEED, default 1), so a CI run repeats the previous run's
# inputs as far as its time allows; set FUZZ_SEED=0 for libFuzzer's time-based seed in longer campaigns.
# A seed input that fails always fails the script. A new finding of the timed run fails it too, unless
# FUZZ_NEW_FINDINGS_FAIL=0 (the tests set this: a finding is then printed, its input kept, and CI goes on,
# so that a random discovery does not block unrelated work; add the input to the corpus and fix it).
#   scripts/fuzz.sh [TARGET] [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:-all}
seconds=${2:-20}
command -v clang++-14 >/dev/null || { echo "fuzz: clang++-14 missing (scripts/install-deps.sh installs it)" >&2; exit 1; }
mkdir -p build
cmake --preset fuzz -DCMAKE_CXX_COMPILER_LAUNCHER="$(command -v ccache || true)" > build/fuzz-configure.log 2>&1 ||
  { cat build/fuzz-configure.log >&2; exit 1; }
rm -f build/fuzz-configure.log
cmake --build --preset fuzz
names=()
for corpus in fuzz/*_corpus; do
  name=$(basename "$corpus" _corpus)
  [ "$target" = all ] || [ "$target" = "$name" ] && names+=("$name")
done
[ ${#names[@]} -gt 0 ] || { echo "fuzz: no target named $target (have: $(ls fuzz | sed -n 's/_corpus$//p' | tr '\n' ' '))" >&2; exit 1; }
status=0
for name in "${names[@]}"; do
  bin=build/fuzz/fuzz/fuzz_$name
  work=build/fuzz/corpus/$name
  crashes=build/fuzz/crashes/$name
  mkdir -p "$work" "$crashes"
  echo "fuzz: $name: replaying $(ls fuzz/${name}_corpus | wc -l) seed inputs, then fuzzing for ${seconds} s"
  if ! "$bin" -runs=0 "fuzz/${name}_corpus" > "build/fuzz/$name.replay.log" 2>&1; then
    echo "fuzz: $name: a seed input fails (build/fuzz/$name.replay.log)" >&2; status=1; continue
  fi
  if "$bin" -seed="${FUZZ_SEED:-1}" -timeout=10 -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$crashes/" "$work" "fuzz/${name}_corpus" \
      > "build/fuzz/$name.log" 2>&1; then
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|cov:" "build/fuzz/$name.log" | tail -3 | sed "s/^/fuzz: $name: /"
  else
    echo "fuzz: $name: NEW FINDING (crash or hang), input in $crashes (log build/fuzz/$name.log)" >&2
    tail -30 "build/fuzz/$name.log" >&2
    [ "${FUZZ_NEW_FINDINGS_FAIL:-1}" = 0 ] || status=1
  fi
done
exit $status
