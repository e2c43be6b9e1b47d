#!/usr/bin/env bash
# Builds the microbenchmarks (if needed) and runs them pinned, 5 repetitions each, then prints
# the medians and the side-by-side ratios. The ring benchmark's producer and consumer take one
# core each (taskset -c 0,1); the single-threaded benchmarks run on core 0.
# Usage: bench/micro.sh [OUT_DIR [BENCHMARK_FLAGS...]]
#   OUT_DIR defaults to build-bench/micro (JSON and console output go there); further flags go
#   to every benchmark binary, e.g. --benchmark_min_time=0.01 for a quick check of the script.
#   TOPEX_BENCH_BUILD names another build directory (default build-bench).
# The ring benchmark runs 9 repetitions in random order across its cases, so that the three
# queues share the machine's good and bad minutes (its rates swing several-fold on a VM).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${TOPEX_BENCH_BUILD:-build-bench}"
out="${1:-$build/micro}"
extra=("${@:2}")
[ -f "$build/CMakeCache.txt" ] ||
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DTOPEX_WERROR=ON >/dev/null
cmake --build "$build" -j2 --target bench_mapping bench_core bench_spsc_ring >/dev/null
mkdir -p "$out"

flags=(--benchmark_repetitions=5 --benchmark_report_aggregates_only=true)
ring_flags=(--benchmark_repetitions=9 --benchmark_report_aggregates_only=true
            --benchmark_enable_random_interleaving=true)
run() {  # binary cores [flags...]
  local name=$1 cores=$2
  local f=("${@:3}")
  [ ${#f[@]} -gt 0 ] || f=("${flags[@]}")
  echo "== $name, taskset -c $cores, $(uptime)" | tee "$out/$name.load"
  taskset -c "$cores" "$build/bench/$name" "${f[@]}" "${extra[@]}" \
    --benchmark_out="$out/$name.json" --benchmark_out_format=json >"$out/$name.txt"
  grep -v -E '_(mean|stddev|cv)( |$)' "$out/$name.txt"
}
run bench_mapping 0
run bench_core 0
run bench_spsc_ring 0,1 "${ring_flags[@]}"

/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
med = {}
for name in ("bench_mapping", "bench_core", "bench_spsc_ring"):
    for b in json.load(open(f"{out}/{name}.json"))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            med[b["run_name"]] = b

print("\n== medians of the repetitions (wall ms, CPU ms, items/s)")
for run, b in med.items():
    ips = b.get("items_per_second")
    print(f"{run:62s} {b['real_time']:10.3f} {b['cpu_time']:10.3f}"
          + (f" {ips / 1e6:10.2f} M/s" if ips else ""))

def ratio(a, b, key):
    return med[b][key] / med[a][key]

print("\n== scan insertion: insertPointCloud time / insertScan time (wall, CPU)")
ours = "BM_InsertScan/iterations:30"
for d in (1, 0):
    ref = f"BM_OctomapInsertPointCloud/discretize:{d}/iterations:30"
    print(f"discretize={'true ' if d else 'false'}  {ratio(ours, ref, 'real_time'):5.2f}x"
          f"  {ratio(ours, ref, 'cpu_time'):5.2f}x"
          + ("   (target >= 2x: same occupancy)" if d else "   (occupancy differs slightly)"))

print("\n== ring throughput: SpscRing items/s over Boost spsc_queue and over the mutex queue")
for t in ("std::int64_t", "Msg64"):
    for cap in (1024, 65536):
        run = lambda q: f"BM_Transfer<{q}, {t}>/{cap}/real_time"
        r = med[run("Ours")]["items_per_second"]
        print(f"{t:13s} capacity {cap:6d}: {r / med[run('Boost')]['items_per_second']:6.2f}x Boost"
              f"  {r / med[run('MutexDeque')]['items_per_second']:7.2f}x mutex"
              "   (targets >= 1x, >= 5x)")
PY
