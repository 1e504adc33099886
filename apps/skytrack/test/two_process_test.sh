#!/usr/bin/env bash
# The seed-000 system as two processes over the real protocols on loopback (issue 13 item 4):
# `skytrack sim --mavlink` (the simulator as a PX4-like vehicle, its camera as H.264 RTP) and
# `skytrack follow` (the onboard job); then `skytrack follow` is stopped mid-flight:
#   KILL: SIGKILL, no chance to release the vehicle: the emulated vehicle must hold by its own
#         offboard-loss failsafe (PX4's COM_OF_LOSS_T), not fly on;
#   TERM: SIGTERM (as Ctrl-C): follow switches the vehicle to hold itself before it exits (no failsafe);
#   FLY:  follow flies the default scenario for 64 s and ends by itself; the target must stay in view
#         >= 98 % of the time with every occlusion re-acquired, as in the lockstep run.
# Checks: the companion connected, armed, switched to OFFBOARD, got the operator's selection over
# MAVLink, tracked the frames it received, and the vehicle ended in AUTO.LOITER at rest.
# Usage: two_process_test.sh SKYTRACK_BIN WORK_DIR KILL|TERM|FLY. Exit 77: skipped (GStreamer's H.264 plugins missing).
set -euo pipefail
BIN="$1"
WORK="$2"
SIGNAL="${3:-KILL}"
if ! command -v gst-inspect-1.0 >/dev/null || ! gst-inspect-1.0 avdec_h264 >/dev/null 2>&1 || ! gst-inspect-1.0 rtph264depay >/dev/null 2>&1; then
  echo "SKIP: GStreamer's H.264 receive plugins are missing (Debian: gstreamer1.0-plugins-good gstreamer1.0-libav gstreamer1.0-tools; scripts/install-deps.sh installs them)"
  exit 77
fi
rm -rf "$WORK" && mkdir -p "$WORK"
# Ports from the process id, so that parallel runs on one machine do not meet.
MAV_PORT=$((20000 + ($$ % 20000)))
VID_PORT=$((MAV_PORT + 2))
"$BIN" sim --seed 1 --duration 120 --mavlink "udpout://127.0.0.1:$MAV_PORT" --video-out "udp://127.0.0.1:$VID_PORT" \
  --output "$WORK/sim" --companion-log "$WORK/follow" -q > "$WORK/sim.out" 2> "$WORK/sim.err" &
SIM=$!
# The companion set-up is written before the flight starts.
for _ in $(seq 1 100); do [ -f "$WORK/sim/companion.yaml" ] && break; sleep 0.1; done
FOLLOW_DURATION=()
[ "$SIGNAL" = FLY ] && FOLLOW_DURATION=(--duration 64)
"$BIN" follow --vehicle "udp://127.0.0.1:$MAV_PORT" --video "udp://:$VID_PORT" --arm --config "$WORK/sim/companion.yaml" \
  "${FOLLOW_DURATION[@]}" --output "$WORK/follow" -q > "$WORK/follow.out" 2> "$WORK/follow.err" &
FOLLOW=$!
if [ "$SIGNAL" = FLY ]; then
  wait "$FOLLOW" || { echo "FAIL: skytrack follow failed:"; tail -5 "$WORK/follow.err"; kill "$SIM"; exit 1; }
else
  # Until the companion has tracked 150 frames (5 s at 30 Hz), however long the start takes on a loaded machine.
  for _ in $(seq 1 600); do
    [ -f "$WORK/follow/pipeline_frames.csv" ] && [ "$(grep -c tracking "$WORK/follow/pipeline_frames.csv" || true)" -ge 150 ] && break
    kill -0 "$FOLLOW" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$FOLLOW" || { echo "FAIL: skytrack follow ended early:"; tail -5 "$WORK/follow.err"; kill "$SIM"; exit 1; }
  kill "-$SIGNAL" "$FOLLOW"
  wait "$FOLLOW" 2>/dev/null || true
fi
# The vehicle's answer to the companion's end takes 1 s (the failsafe) and then it slows down: 4 s, then
# the simulator is stopped as Ctrl-C would (it writes everything it recorded).
sleep 4
kill -TERM "$SIM"
wait "$SIM" || { echo "FAIL: skytrack sim --mavlink failed:"; tail -5 "$WORK/sim.err"; exit 1; }
"$BIN" tlog "$WORK/follow/flight.tlog" > "$WORK/tlog.txt"
python3 - "$WORK" "$SIGNAL" <<'PY'
import csv, json, math, sys
work, signal = sys.argv[1], sys.argv[2]
s = json.load(open(f"{work}/sim/summary.json"))
st, tp = s["sitl"], s.get("two_process", {})
fails = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: fails.append(what)
check(st["companion_heard"], "the companion was heard")
check(st["selection_acked"], "the operator's selection (MAV_CMD_CAMERA_TRACK_RECTANGLE) was accepted")
check(st["armed"], "the vehicle was armed")
if signal == "KILL":
    check(st["failsafes"] >= 1, f"the offboard-loss failsafe fired after the companion died ({st['failsafes']})")
elif signal == "FLY":
    f = json.load(open(f"{work}/follow/summary.json"))
    check(f["ended_by"] == "end" and f["released_to_hold"] == "accepted", "follow ended after 64 s and released the vehicle to hold")
    check(tp.get("scored_until_s", 0) >= 60, f"at least 60 s were flown and scored ({tp.get('scored_until_s', 0):.1f} s)")
    check(tp.get("target_in_view_fraction", 0) >= 0.98, f"the target stayed in view ({tp.get('target_in_view_fraction', 0):.3f} >= 0.98)")
    check(tp.get("reacquired_occlusions", -1) == tp.get("occlusions", -2), f"every occlusion was re-acquired ({tp.get('reacquired_occlusions')}/{tp.get('occlusions')})")
else:
    f = json.load(open(f"{work}/follow/summary.json"))
    check(f["ended_by"] == "signal 15", f"follow stopped on SIGTERM ({f['ended_by']})")
    check(f["released_to_hold"] == "accepted", f"follow switched the vehicle to hold ({f['released_to_hold']})")
    check(st["failsafes"] == 0, f"so no failsafe was needed ({st['failsafes']})")
check(st["final_mode"] == "AUTO.LOITER", f"the vehicle ended holding (mode {st['final_mode']})")
rows = list(csv.DictReader(open(f"{work}/sim/sitl_control.csv")))
last = rows[-1]
speed = math.hypot(float(last["uav_vn_m_s"]), float(last["uav_ve_m_s"]))
check(speed < 0.3, f"the vehicle is at rest at the end ({speed:.2f} m/s)")
# Before the kill: the companion flew it (set-points made it move or turn) and tracked what it saw (a
# protocol check, not a quality one: on a loaded machine real-time tracking suffers; the quality figures
# are docs/BENCHMARKS.md's, from scripts/two_process.sh on a quiet machine).
check(tp.get("companion_frames", 0) > 150, f"the companion processed frames ({tp.get('companion_frames', 0)})")
check(tp.get("matched_frames", 0) >= 0.9 * max(1, tp.get("companion_frames", 0) - 2), "its frames match the simulator's captures")
check(tp.get("frames_tracked_fraction", 0) > 0.25, f"it tracked the target in its frames ({tp.get('frames_tracked_fraction', 0):.3f})")
yaws = [float(r["uav_yaw_deg"]) for r in rows]
moved = max(yaws) - min(yaws) > 2 or max(float(r["uav_n_m"]) for r in rows) - min(float(r["uav_n_m"]) for r in rows) > 0.5
check(moved, "the companion's set-points flew the vehicle")
# The flight log has every frame: the set-points streamed at 20 Hz or more, and none were lost on loopback.
rates = {}
for line in open(f"{work}/tlog.txt"):
    p = line.split()
    if len(p) == 5 and p[0].isdigit():
        rates[(p[0], p[1], p[2])] = float(p[4])
sp = rates.get(("1", "191", "SET_POSITION_TARGET_LOCAL_NED"), 0.0)
check(sp >= 18.0, f"the flight log shows set-points at {sp:.1f} Hz")
check(rates.get(("1", "1", "HEARTBEAT"), 0.0) > 0.5, "and the autopilot's heartbeats")
sys.exit(1 if fails else 0)
PY
