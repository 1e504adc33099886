#!/usr/bin/env bash
# The seed-000 system as two processes on loopback, for the figures of docs/BENCHMARKS.md (issue 13):
# `skytrack sim --mavlink` (the simulator as a PX4- or ArduCopter-like vehicle, camera as H.264 RTP) and
# `skytrack follow`, in real time; then the lockstep run of the same scenario, seed and duration.
#   scripts/two_process.sh OUT [SEED] [DURATION_S] [SCENARIO_YAML] [px4|ardupilot]
# Environment: PIN=1 runs the simulator on CPU 0 and the companion on CPU 1 (taskset), so the companion's
# latency is one core's; RTF=F runs the simulator at F simulated seconds per second (e.g. 0.5 at 720p when
# rendering cannot keep up in real time).
# Writes OUT/sim (truth, summary.json with the joined two-process metrics), OUT/follow (the companion's
# outputs) and OUT/lockstep, and prints one line per run. Needs a built tree (build/release).
set -euo pipefail
OUT="$1"
SEED="${2:-1}"
DURATION="${3:-70}"
SCENARIO="${4:-}"
AUTOPILOT="${5:-px4}"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN="${SKYTRACK_BIN:-$ROOT/build/release/apps/skytrack/skytrack}"
MAV_PORT=$((20000 + ($$ % 20000)))
VID_PORT=$((MAV_PORT + 2))
SIM_PIN=()
FOLLOW_PIN=()
if [ "${PIN:-0}" = 1 ]; then SIM_PIN=(taskset -c 0); FOLLOW_PIN=(taskset -c 1); fi
RTF="${RTF:-1}"
SC=()
[ -n "$SCENARIO" ] && SC=(--scenario "$SCENARIO")
rm -rf "$OUT" && mkdir -p "$OUT"
"${SIM_PIN[@]}" "$BIN" sim "${SC[@]}" --seed "$SEED" --duration "$DURATION" --autopilot "$AUTOPILOT" --real-time-factor "$RTF" \
  --mavlink "udpout://127.0.0.1:$MAV_PORT" --video-out "udp://127.0.0.1:$VID_PORT" \
  --output "$OUT/sim" --companion-log "$OUT/follow" -q > "$OUT/sim.out" 2> "$OUT/sim.err" &
SIM=$!
for _ in $(seq 1 100); do [ -f "$OUT/sim/companion.yaml" ] && break; sleep 0.1; done
# The companion stops 4 s before the simulator so that its log is complete when the simulator joins it.
"${FOLLOW_PIN[@]}" "$BIN" follow --vehicle "udp://127.0.0.1:$MAV_PORT" --video "udp://:$VID_PORT" --arm --config "$OUT/sim/companion.yaml" \
  --duration "$(python3 -c "print(max(1.0, $DURATION / $RTF - 4))")" --output "$OUT/follow" -q > "$OUT/follow.out" 2> "$OUT/follow.err"
wait "$SIM"
"$BIN" sim "${SC[@]}" --seed "$SEED" --duration "$DURATION" --no-video --no-plots -q --output "$OUT/lockstep" > "$OUT/lockstep.out" 2>&1
python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
s = json.load(open(f"{out}/sim/summary.json")); tp = s["two_process"]
f = json.load(open(f"{out}/follow/summary.json"))
l = json.load(open(f"{out}/lockstep/summary.json"))
lat = f["latency_arrival_to_setpoint_ms"]
print(f"seed {s['seed']} {s['scenario']} {s['autopilot']}: two-process in view {tp['target_in_view_fraction']:.3f}, "
      f"tracked {tp['frames_tracked_fraction']:.3f}, occlusions {tp['reacquired_occlusions']}/{tp['occlusions']}, "
      f"following RMSE {tp['following_distance_rmse_m']:.2f} m, scored to {tp['scored_until_s']:.1f} s | "
      f"lockstep in view {l['target_in_view_fraction']:.3f}, tracked {l['frames_tracked_fraction']:.3f}, "
      f"occlusions {l['reacquired_occlusions']}/{l['occlusions']}, RMSE {l['following_distance_rmse_m']:.2f} m | "
      f"latency median {lat['median']:.2f} ms, p99 {lat['p99']:.2f} ms; video dropped {f['video']['dropped']}/{f['video']['delivered'] + f['video']['dropped']}, "
      f"sim late steps {s['sitl']['late_steps']}")
PY
