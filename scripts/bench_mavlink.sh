#!/usr/bin/env bash
# MAVLink codec rates against node-mavlink on the same 3412 packets, both on one core (CPU 0 unless
# CPU=N). Needs the release build (mavlink_bench) and the npm peers (scripts/install-peers.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
cpu=${CPU:-0}
peer=modules/mavlink/test/peer
capture=$peer/node_modules/node-mavlink/examples/mavlink-v2-3412-packets.bin
bench=build/release/modules/mavlink/mavlink_bench
[ -x "$bench" ] || { echo "bench_mavlink: build first (scripts/build.sh mavlink_bench)" >&2; exit 1; }
[ -f "$capture" ] || { echo "bench_mavlink: run scripts/install-peers.sh first" >&2; exit 1; }
ours=$(taskset -c "$cpu" "$bench" --benchmark_format=json 2>/dev/null)
theirs=$(cd "$peer" && taskset -c "$cpu" node bench.cjs "node_modules/node-mavlink/examples/mavlink-v2-3412-packets.bin")
python3 - "$ours" "$theirs" <<'PY'
import json, sys
ours = {b["name"]: b["msgs_per_s"] for b in json.loads(sys.argv[1])["benchmarks"]}
theirs = json.loads(sys.argv[2])
rows = [("decode: frames, CRC, every field by name", ours["BM_DecodeFramesAndFields"], theirs["decode_msgs_per_s"]),
        ("encode: payload to frame (truncation, CRC)", ours["BM_Encode"], theirs["encode_msgs_per_s"])]
print("| | skytrack msgs/s | node-mavlink 2.3.0 msgs/s | ratio |")
print("| --- | ---: | ---: | ---: |")
for name, a, b in rows:
    print(f"| {name} | {a:,.0f} | {b:,.0f} | {a / b:.1f}x |")
print(f"| decode: frames and CRC only (no field decoding; node-mavlink has no such path) | {ours['BM_DecodeFrames']:,.0f} | | |")
PY
