#!/usr/bin/env bash
# Overload: topexd flies the built-in cave simulator on 2 cores while stress-ng keeps both of
# them busy. Three runs of SECONDS each, all pinned to the same cores: no load (the baseline);
# `stress-ng --cpu 2` with the config as given (config/nuc.yaml: pinned SCHED_FIFO threads where
# the machine allows it); and the same load with every stage at normal scheduling (the config's
# fifo_priority values set to 0), the case of a machine that grants no real-time priority.
# An independent autopilot (tools/mavlink_peer/autopilot.js, node-mavlink) times each setpoint on
# arrival, at SCHED_FIFO priority 90 where the machine allows it, so that the gaps are the
# daemon's and not the observer's own wait for a core; the daemon's memory is sampled every second. Prints a Markdown table: the stream's rate
# and gaps, deadline misses, shed and dropped work, latencies and peak memory.
#
#   bench/overload.sh [SECONDS [CONFIG [OUT]]]    defaults: 120, config/nuc.yaml, /tmp/topex-overload
#   TOPEX_BUILD=build-x   the build directory (default build)
#   TOPEX_BENCH_CORES=0,1 the cores (default 0,1)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-120}"
config="${2:-config/nuc.yaml}"
out="${3:-/tmp/topex-overload}"
build="${TOPEX_BUILD:-build}"
cores="${TOPEX_BENCH_CORES:-0,1}"
ncores=$(awk -F, '{print NF}' <<<"$cores")
[ -x "$build/topexd" ] || { echo "overload.sh: $build/topexd missing; run tools/setup.sh first" >&2; exit 2; }
command -v stress-ng >/dev/null || { echo "overload.sh: stress-ng missing; run tools/setup.sh" >&2; exit 2; }
[ -d tools/mavlink_peer/node_modules ] || { echo "overload.sh: tools/mavlink_peer/node_modules missing; run tools/setup.sh" >&2; exit 2; }
rm -rf "$out" && mkdir -p "$out"
sed -E 's/fifo_priority: *[0-9]+/fifo_priority: 0/g' "$config" >"$out/normal.yaml"

# run NAME CONFIG STRESS(0|1)
run() {
  local name=$1 cfg=$2 stress=$3
  echo "overload.sh: $name: ${seconds} s on cores $cores$([ "$stress" = 1 ] && echo ", stress-ng --cpu $ncores")"
  local observer=()
  chrt -f 90 true 2>/dev/null && observer=(chrt -f 90)
  "${observer[@]}" node tools/mavlink_peer/autopilot.js --seconds "$((seconds + 60))" --pose \
    >"$out/$name.autopilot.txt" &
  local autopilot=$!
  local port=
  for _ in $(seq 100); do
    port=$(head -1 "$out/$name.autopilot.txt" | sed -nE 's/.*"port": *([0-9]+).*/\1/p')
    [ -n "$port" ] && break
    sleep 0.1
  done
  [ -n "$port" ] || { echo "overload.sh: the autopilot did not start" >&2; exit 1; }
  local stress_pid=
  if [ "$stress" = 1 ]; then
    stress-ng --cpu "$ncores" --taskset "$cores" --timeout "$((seconds + 30))s" --metrics-brief \
      >"$out/$name.stress.txt" 2>&1 &
    stress_pid=$!
    sleep 1
  fi
  taskset -c "$cores" "$build/topexd" --config "$cfg" --sensor sim --world cave \
    --fc-bind 127.0.0.1:0 --fc-send "127.0.0.1:$port" --duration "$seconds" \
    --stats "$out/$name.json" --control-socket "$out/$name.sock" 2>"$out/$name.log" &
  local daemon=$!
  echo "t_s,vmrss_kib,vmhwm_kib" >"$out/$name.rss.csv"
  local t=0
  while kill -0 "$daemon" 2>/dev/null; do
    local rss hwm
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$daemon/status" 2>/dev/null || true)
    hwm=$(awk '/^VmHWM:/ {print $2}' "/proc/$daemon/status" 2>/dev/null || true)
    [ -n "$rss" ] && echo "$t,$rss,$hwm" >>"$out/$name.rss.csv"
    sleep 1
    t=$((t + 1))
  done
  wait "$daemon" || { echo "overload.sh: topexd exited with $? ($name); see $out/$name.log" >&2; exit 1; }
  wait "$autopilot" || true
  sed -n 2p "$out/$name.autopilot.txt" >"$out/$name.autopilot.json"
  if [ -n "$stress_pid" ]; then
    kill -INT "$stress_pid" 2>/dev/null || true
    wait "$stress_pid" 2>/dev/null || true
  fi
}

run idle "$config" 0
run stress "$config" 1
run stress-normal "$out/normal.yaml" 1

python3 - "$out" "$seconds" "$cores" "$config" <<'PY'
import csv, json, sys
out, seconds, cores, config = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
names = ["idle", "stress", "stress-normal"]
runs = {}
for n in names:
    s = json.load(open(f"{out}/{n}.json"))
    a = json.load(open(f"{out}/{n}.autopilot.json"))
    t = a["times_ms"].get("SET_POSITION_TARGET_LOCAL_NED", [])
    gaps = sorted((b - x) / 1000.0 for x, b in zip(t, t[1:]))
    rss = [r for r in csv.DictReader(open(f"{out}/{n}.rss.csv"))]
    runs[n] = dict(s=s, t=t, gaps=gaps, rss=rss, status=a["statustext"])
print(f"\nOverload, {seconds} s per run on the cave, cores {cores}, {config}\n")
print("| | " + " | ".join(names) + " |\n|---|" + "---:|" * len(names))
def row(label, f):
    print(f"| {label} | " + " | ".join(f(runs[n]) for n in names) + " |")
row("setpoints, rate", lambda r: f"{len(r['t'])}, {(len(r['t']) - 1) / ((r['t'][-1] - r['t'][0]) / 1000.0):.1f} Hz")
row("setpoint gap p50 / p99 / max s", lambda r: "{:.3f} / {:.3f} / {:.3f}".format(
    r["gaps"][len(r["gaps"]) // 2], r["gaps"][int(len(r["gaps"]) * 0.99)], r["gaps"][-1]))
row("end to end p50 / p99 / max ms", lambda r: "{p50_ms:.1f} / {p99_ms:.1f} / {max_ms:.1f}".format(**r["s"]["end_to_end"]))
row("deadline misses: end to end / all stages", lambda r: f"{r['s']['end_to_end']['misses']} / {r['s']['deadline_misses_total']}")
row("misses told by STATUSTEXT", lambda r: str(max([int(x.split('(')[1].split()[0]) for x in r["status"] if "deadline misses" in x] or [0])))
row("scans in / planned", lambda r: f"{r['s']['exploration']['scans_in']} / {r['s']['exploration']['scans_planned']}")
row("skipped / degraded / ring drops", lambda r: f"{r['s']['skipped_scans']} / {r['s']['degraded_total']} / {r['s']['drops_total']}")
row("stage misses", lambda r: ", ".join(f"{k} {v['misses']}" for k, v in r["s"]["stages"].items() if v["misses"]) or "none")
row("FIFO threads", lambda r: str(sum(1 for t in r["s"]["threads"].values() if t["fifo"])))
row("peak RSS (VmHWM) MiB", lambda r: f"{max(int(x['vmhwm_kib']) for x in r['rss']) / 1024.0:.1f}")
row("RSS at the end MiB", lambda r: f"{int(r['rss'][-1]['vmrss_kib']) / 1024.0:.1f}")
row("coverage", lambda r: f"{100.0 * r['s']['exploration']['coverage']:.1f} %")
row("collisions", lambda r: str(r["s"]["exploration"]["collisions"]))
PY
for n in stress stress-normal; do
  echo "stress-ng ($n): $(grep -E 'cpu +[0-9]' "$out/$n.stress.txt" | tail -1 | tr -s ' ')"
done
