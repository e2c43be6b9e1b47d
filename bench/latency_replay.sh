#!/usr/bin/env bash
# The latency benchmark on the replay path: one hardware-in-the-loop flight is recorded once
# (topex sim --serve playing the drone, topexd --sensor vlp16 --record), then replayed at the
# recorded pace through the serial and the staged pipeline, each pinned to the same 2 cores,
# and their end-to-end and per-stage latencies printed side by side as a Markdown table.
#
#   bench/latency_replay.sh [SECONDS [CONFIG [OUT]]]    defaults: 180, config/nuc.yaml, /tmp/topex-latency
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-180}"
config="${2:-config/nuc.yaml}"
out="${3:-/tmp/topex-latency}"
cores="${TOPEX_BENCH_CORES:-0,1}"
for b in build/topexd build/topex; do
  [ -x "$b" ] || { echo "latency_replay.sh: $b missing; run tools/setup.sh first" >&2; exit 2; }
done
rm -rf "$out" && mkdir -p "$out"

echo "latency_replay.sh: recording a ${seconds} s flight on the cave into $out/recording"
build/topexd --config "$config" --sensor vlp16 --sensor-bind 127.0.0.1:2368 \
  --fc-bind 127.0.0.1:14540 --fc-send 127.0.0.1:14580 --duration "$((seconds + 5))" \
  --record "$out/recording" --stats "$out/live.json" 2>"$out/live.log" &
daemon=$!
build/topex sim --serve --world cave --time-limit "$seconds" --out "$out/hil" --no-plots --quiet \
  >"$out/hil.txt"
wait "$daemon"

for pipeline in serial staged; do
  echo "latency_replay.sh: replaying through the $pipeline pipeline on cores $cores"
  taskset -c "$cores" build/topexd --config "$config" --sensor replay --replay "$out/recording" \
    --pipeline "$pipeline" --fc-bind 127.0.0.1:0 --fc-send 127.0.0.1:9 \
    --stats "$out/$pipeline.json" 2>"$out/$pipeline.log"
done

python3 - "$out" "$seconds" "$cores" <<'PY'
import json, sys
out, seconds, cores = sys.argv[1], sys.argv[2], sys.argv[3]
runs = {p: json.load(open(f"{out}/{p}.json")) for p in ("serial", "staged")}
print(f"\nReplay of one {seconds} s hardware-in-the-loop flight (cave), cores {cores}\n")
print("| | serial | staged |\n|---|---:|---:|")
def row(name, f):
    print(f"| {name} | " + " | ".join(f(runs[p]) for p in ("serial", "staged")) + " |")
e = lambda k: (lambda s: f"{s['end_to_end'][k]:.1f}")
row("end-to-end p50 ms", e("p50_ms"))
row("end-to-end p99 ms", e("p99_ms"))
row("end-to-end max ms", e("max_ms"))
row("end-to-end misses", lambda s: str(s["end_to_end"]["misses"]))
row("scans in / planned", lambda s: f"{s['exploration']['scans_in']} / {s['exploration']['scans_planned']}")
row("drops / shed", lambda s: f"{s['drops_total']} / {s['shed_total']}")
row("graph nodes at the end", lambda s: str(s["exploration"]["graph"]["nodes"]))
for stage in ("ingest", "polyhedron", "der", "graph", "planning"):
    row(f"{stage} p50 / p99 / max ms", lambda s, st=stage: (
        "{p50_ms:.1f} / {p99_ms:.1f} / {max_ms:.1f}".format(**s["stages"][st]) if st in s["stages"] else "–"))
PY
