#!/usr/bin/env bash
# Soak: one long simulated mission (topexd --sensor sim on the cave, in real time) with the
# daemon's resident memory sampled every few seconds, to show that memory grows while the map
# grows and is flat once exploration is complete. Writes OUT/rss.csv (one row per sample:
# seconds since start, VmRSS and VmHWM in KiB, the planner's explored volume, coverage, planner
# and operator state from `topex ctl status --json`) and prints a Markdown summary: start, peak
# and end RSS, and the least-squares slope over the last half of the run and over the time
# after exploration completed.
#
#   bench/soak.sh [SECONDS [CONFIG [OUT]]]    defaults: 1500, config/nuc.yaml, /tmp/topex-soak
#   bench/soak.sh --report OUT                 the summary of a finished run again
#   TOPEX_BUILD=build-x   the build directory (default build)
#   TOPEX_BENCH_CORES=0,1 the cores the daemon is pinned to (default 0,1)
#   TOPEX_SOAK_PERIOD=5   seconds between samples
set -euo pipefail
cd "$(dirname "$0")/.."
report_only=0
if [ "${1:-}" = "--report" ]; then
  report_only=1
  out="${2:?soak.sh --report OUT}"
  set -- "$(tail -1 "$out/rss.csv" | cut -d, -f1)" "$(cat "$out/config" 2>/dev/null || echo '?')" "$out"
fi
seconds="${1:-1500}"
config="${2:-config/nuc.yaml}"
out="${3:-/tmp/topex-soak}"
build="${TOPEX_BUILD:-build}"
cores="${TOPEX_BENCH_CORES:-0,1}"
period="${TOPEX_SOAK_PERIOD:-5}"
if [ "$report_only" = 0 ]; then
for b in "$build/topexd" "$build/topex"; do
  [ -x "$b" ] || { echo "soak.sh: $b missing; run tools/setup.sh first" >&2; exit 2; }
done
rm -rf "$out" && mkdir -p "$out"
echo "$config" >"$out/config"
socket="$out/control.sock"

echo "soak.sh: topexd --sensor sim on the cave for ${seconds} s, cores $cores, sampling every ${period} s into $out/rss.csv"
taskset -c "$cores" "$build/topexd" --config "$config" --sensor sim --world cave \
  --duration "$seconds" --stats "$out/stats.json" --control-socket "$socket" 2>"$out/topexd.log" &
daemon=$!
trap 'kill "$daemon" 2>/dev/null || true' EXIT

echo "t_s,vmrss_kib,vmhwm_kib,explored_m3,coverage,planner,state" >"$out/rss.csv"
start=$(date +%s.%N)
while kill -0 "$daemon" 2>/dev/null; do
  status_file="/proc/$daemon/status"
  rss=$(awk '/^VmRSS:/ {print $2}' "$status_file" 2>/dev/null || true)
  hwm=$(awk '/^VmHWM:/ {print $2}' "$status_file" 2>/dev/null || true)
  [ -n "$rss" ] || break
  ctl=$("$build/topex" ctl status --json --socket "$socket" --timeout 2000 2>/dev/null || true)
  fields=$(printf '%s' "$ctl" | python3 -c '
import json, sys
try:
    s = json.loads(sys.stdin.read())["status"]
    cov = s.get("coverage")
    print("{:.1f},{},{},{}".format(s["explored_volume_m3"], "" if cov is None else "{:.4f}".format(cov),
                                   s["planner_status"], s["state"]))
except Exception:
    print(",,,")
')
  now=$(date +%s.%N)
  t=$(awk -v a="$start" -v b="$now" 'BEGIN {printf "%.1f", b - a}')
  echo "$t,$rss,$hwm,$fields" >>"$out/rss.csv"
  sleep "$period"
done
wait "$daemon" || { echo "soak.sh: topexd exited with $?; see $out/topexd.log" >&2; exit 1; }
trap - EXIT
fi

python3 - "$out" "$seconds" "$cores" "$config" <<'PY'
import csv, json, sys
out, seconds, cores, config = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
rows = [r for r in csv.DictReader(open(f"{out}/rss.csv")) if r["vmrss_kib"]]
t = [float(r["t_s"]) for r in rows]
rss = [int(r["vmrss_kib"]) / 1024.0 for r in rows]  # MiB

def slope(ts, ys):
    """Least-squares slope in MiB per minute."""
    n = len(ts)
    if n < 3:
        return float("nan")
    mt, my = sum(ts) / n, sum(ys) / n
    sxx = sum((x - mt) ** 2 for x in ts)
    return 60.0 * sum((x - mt) * (y - my) for x, y in zip(ts, ys)) / sxx if sxx > 0 else float("nan")

half = [i for i, x in enumerate(t) if x >= t[-1] / 2]
done = next((i for i, r in enumerate(rows) if r["planner"] == "complete"), None)
# The map has stopped growing once the known volume is within 0.1 % of its final value.
known = [float(r["explored_m3"]) if r["explored_m3"] else 0.0 for r in rows]
still = next((i for i, v in enumerate(known) if v >= 0.999 * known[-1]), None)
stats = json.load(open(f"{out}/stats.json"))
ex = stats["exploration"]
peak = max(rss)
print(f"\nSoak: topexd --sensor sim, cave, {seconds:.0f} s, cores {cores}, {config}; {len(rows)} samples\n")
print("| what | value |\n|---|---:|")
up = next((i for i, r in enumerate(rows) if r["planner"]), 0)
print(f"| RSS at the first status answer ({t[up]:.0f} s, the world built) | {rss[up]:.1f} MiB |")
print(f"| RSS peak (at {t[rss.index(peak)]:.0f} s) | {peak:.1f} MiB |")
print(f"| RSS at the end ({t[-1]:.0f} s) | {rss[-1]:.1f} MiB |")
print(f"| VmHWM at the end | {int(rows[-1]['vmhwm_kib']) / 1024.0:.1f} MiB |")
print(f"| slope over the last half ({t[half[0]]:.0f}–{t[-1]:.0f} s) | {slope([t[i] for i in half], [rss[i] for i in half]):+.3f} MiB/min |")
if done is not None:
    after = list(range(done, len(rows)))
    print(f"| exploration complete at | {t[done]:.0f} s ({float(rows[done]['explored_m3']):.0f} m³ known) |")
    print(f"| RSS at completion / end | {rss[done]:.1f} / {rss[-1]:.1f} MiB |")
    print(f"| slope after completion ({t[done]:.0f}–{t[-1]:.0f} s) | {slope([t[i] for i in after], [rss[i] for i in after]):+.3f} MiB/min |")
else:
    print("| exploration complete at | not within the run |")
if still is not None and still < len(rows) - 2:
    after = list(range(still, len(rows)))
    print(f"| known volume within 0.1 % of its final {known[-1]:.0f} m³ from | {t[still]:.0f} s |")
    print(f"| RSS then / at the end | {rss[still]:.1f} / {rss[-1]:.1f} MiB |")
    print(f"| slope from then ({t[still]:.0f}–{t[-1]:.0f} s) | {slope([t[i] for i in after], [rss[i] for i in after]):+.3f} MiB/min |")
print(f"| coverage at the end | {100.0 * ex.get('coverage', 0.0):.1f} % |")
print(f"| graph nodes at the end | {ex['graph']['nodes']} |")
print(f"| deadline misses / drops / shed | {stats['deadline_misses_total']} / {stats['drops_total']} / {stats['shed_total']} |")
# RSS every tenth of the run, for the record.
print("\n| t s | RSS MiB | explored m³ | planner |\n|---:|---:|---:|---|")
step = max(1, len(rows) // 10)
for i in list(range(0, len(rows), step)) + ([len(rows) - 1] if (len(rows) - 1) % step else []):
    print(f"| {t[i]:.0f} | {rss[i]:.1f} | {rows[i]['explored_m3']} | {rows[i]['planner']} |")
PY
