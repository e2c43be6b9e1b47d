#!/usr/bin/env bash
# Hardware in the loop against lock-step: the same world, seed and simulated minutes, once in
# lock-step (topex sim) and RUNS times in real time with topexd flying `topex sim --serve` over
# loopback UDP (VLP-16 packets in, MAVLink setpoints out), each pipeline in turn. Prints the
# coverage of every run and each one's ratio to lock-step as a Markdown table.
#
#   bench/hil_coverage.sh [SECONDS [RUNS [PIPELINES [OUT]]]]
#       defaults: 300, 3, "staged serial", /tmp/topex-hil
#   TOPEX_BENCH_WORLD (cave), TOPEX_BENCH_CONFIG (config/nuc.yaml), TOPEX_BENCH_PORT_BASE (23000:
#   the runs use BASE+368 for VLP-16, BASE+540/BASE+580 for MAVLink, away from the defaults a
#   real autopilot or another daemon on this machine may hold).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-300}"
runs="${2:-3}"
pipelines="${3:-staged serial}"
out="${4:-/tmp/topex-hil}"
world="${TOPEX_BENCH_WORLD:-cave}"
config="${TOPEX_BENCH_CONFIG:-config/nuc.yaml}"
base="${TOPEX_BENCH_PORT_BASE:-23000}"
for b in build/topexd build/topex; do
  [ -x "$b" ] || { echo "hil_coverage.sh: $b missing; run tools/setup.sh first" >&2; exit 2; }
done
rm -rf "$out" && mkdir -p "$out"
lidar="127.0.0.1:$((base + 368))"
fc="127.0.0.1:$((base + 540))"
ap="127.0.0.1:$((base + 580))"

echo "hil_coverage.sh: lock-step, $world, $seconds s"
build/topex sim --world "$world" --config "$config" --time-limit "$seconds" --out "$out/lockstep" \
  --no-plots --quiet >"$out/lockstep.txt"

for pipeline in $pipelines; do
  for i in $(seq 1 "$runs"); do
    run="$out/$pipeline-$i"
    echo "hil_coverage.sh: hardware in the loop, $pipeline pipeline, run $i of $runs"
    build/topexd --config "$config" --pipeline "$pipeline" --sensor vlp16 --sensor-bind "$lidar" \
      --fc-bind "$fc" --fc-send "$ap" --duration "$((seconds + 5))" --stats "$run.json" \
      2>"$run.log" &
    daemon=$!
    sleep 1
    kill -0 "$daemon" 2>/dev/null || { echo "hil_coverage.sh: topexd failed, see $run.log" >&2; exit 1; }
    build/topex sim --serve --world "$world" --config "$config" --time-limit "$seconds" \
      --mavlink-send "$fc" --mavlink-bind "$ap" --lidar-send "$lidar" --out "$run" --no-plots \
      --quiet >"$run.txt"
    wait "$daemon"
  done
done

python3 - "$out" "$seconds" "$world" "$runs" $pipelines <<'PY'
import json, statistics, sys
out, seconds, world, runs, pipelines = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5:]
def summary(d):
    return json.load(open(f"{out}/{d}/summary.json"))
lock = summary("lockstep")
print(f"\n{world}, seed {lock['seed']}, {seconds} s: lock-step coverage {100 * lock['coverage']:.1f} %\n")
print("| pipeline | run | coverage | ratio to lock-step | distance m | collisions | e2e p50 / p99 ms |")
print("|---|---:|---:|---:|---:|---:|---:|")
for p in pipelines:
    ratios = []
    for i in range(1, runs + 1):
        s = summary(f"{p}-{i}")
        d = json.load(open(f"{out}/{p}-{i}.json"))
        e = d["end_to_end"]
        r = s["coverage"] / lock["coverage"]
        ratios.append(r)
        print(f"| {p} | {i} | {100 * s['coverage']:.1f} % | {r:.2f} | {s['distance_m']:.0f} | "
              f"{s['collisions']} | {e['p50_ms']:.1f} / {e['p99_ms']:.1f} |")
    print(f"| {p} | median | | **{statistics.median(ratios):.2f}** | | | |")
PY
