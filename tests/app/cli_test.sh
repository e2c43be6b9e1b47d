#!/usr/bin/env bash
# The topex command as a user runs it: bad input gives one clear line and exit 2; a short run
# writes the documented files; the same seed gives the same summary.
set -u
topex="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
fail=0

expect_exit2() {
  local what="$1" pattern="$2"
  shift 2
  "$topex" "$@" >"$work/out.txt" 2>"$work/err.txt"
  local rc=$?
  if [ "$rc" -ne 2 ]; then
    echo "FAIL: $what: exit $rc, expected 2"; fail=1
  elif ! grep -q -- "$pattern" "$work/err.txt"; then
    echo "FAIL: $what: stderr lacks '$pattern':"; cat "$work/err.txt"; fail=1
  else
    echo "ok: $what"
  fi
}

expect_exit2 "unknown world" "unknown world 'atlantis'" sim --world atlantis
expect_exit2 "unknown planner" "unknown planner 'magic'" sim --planner magic
expect_exit2 "bad start" "expected X,Y,Z" sim --start 1,2
expect_exit2 "start inside rock" "not in free space" sim --start 1000,1000,1000
expect_exit2 "negative time limit" "time-limit" sim --time-limit -5
expect_exit2 "missing config" "cannot open config file" sim --config "$work/none.yaml"
printf 'map: {resolution: -2}\n' >"$work/bad.yaml"
expect_exit2 "bad config value" "map.resolution" sim --config "$work/bad.yaml"
expect_exit2 "unknown option" "topex:" sim --bogus

expect_exit2 "bad up axis" "expected x, y or z" sim --up-axis w
expect_exit2 "bad bounds" "XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX" sim --bounds 0,0,0,1,1
expect_exit2 "bench: bad seeds" "expected A-B" bench explore --seeds 5-3
expect_exit2 "bench: unknown planner" "unknown planner 'magic'" bench explore --planners magic
expect_exit2 "bench: unknown world" "unknown world 'atlantis'" bench explore --worlds atlantis

for run in a b; do
  plots=""
  [ "$run" = b ] && plots="--no-plots"
  if ! "$topex" sim --world cave --seed 3 --time-limit 40 --quiet $plots --out "$work/$run" >"$work/$run.log" 2>&1; then
    echo "FAIL: short run $run failed:"; cat "$work/$run.log"; fail=1
  fi
done
for f in summary.json timeline.csv trajectory.csv map.bt footprint.csv graph_nodes.csv graph_edges.csv \
         collisions.csv explored_volume.png top_down.png graph.ply coverage_polyhedra.ply; do
  [ -s "$work/a/$f" ] || { echo "FAIL: run folder lacks $f"; fail=1; }
done
for key in world planner seed sim_time_s explored_volume_m3 detected_volume_m3 reachable_volume_m3 \
           coverage efficiency_m3s efficiency_active_m3s active_time_s time_to_50_s time_to_90_s \
           distance_m avg_speed_ms max_speed_ms \
           collisions completed stop_reason planner_ms; do
  grep -q "\"$key\":" "$work/a/summary.json" || { echo "FAIL: summary.json lacks $key"; fail=1; }
done
head -1 "$work/a/graph.ply" | grep -q '^ply$' || { echo "FAIL: graph.ply is not a PLY file"; fail=1; }
# Timeline: one row per simulated second (header + 41 rows for 0..40 s).
rows=$(wc -l <"$work/a/timeline.csv")
[ "$rows" -eq 42 ] || { echo "FAIL: timeline.csv has $rows lines, expected 42"; fail=1; }
# Determinism: everything but the wall-clock planner timings is identical.
if ! diff <(grep -v planner_ms "$work/a/summary.json") <(grep -v planner_ms "$work/b/summary.json") >/dev/null; then
  echo "FAIL: same seed gave different summaries"; diff "$work/a/summary.json" "$work/b/summary.json"; fail=1
else
  echo "ok: deterministic summary"
fi
grep -q '"explored_volume_m3": 0,' "$work/a/summary.json" && { echo "FAIL: nothing explored"; fail=1; }

# A world file by its YAML name, where the shared worlds are present.
if [ -f "$(dirname "$0")/../../../shared/data/worlds/geb079.bt" ]; then
  if "$topex" sim --world geb079 --planner frontier --time-limit 10 --quiet --no-plots --out "$work/geb" >"$work/geb.log" 2>&1; then
    grep -q '"world": "geb079"' "$work/geb/summary.json" || { echo "FAIL: geb079 summary"; fail=1; }
  else
    echo "FAIL: sim on geb079:"; cat "$work/geb.log"; fail=1
  fi
else
  echo "skip: shared worlds not found next to the repository"
fi

# The worlds list and a one-run benchmark.
"$topex" worlds >"$work/worlds.txt" 2>&1 || { echo "FAIL: topex worlds"; fail=1; }
for w in cave mine tunnel; do
  grep -q "^$w" "$work/worlds.txt" || { echo "FAIL: topex worlds lacks $w"; cat "$work/worlds.txt"; fail=1; }
done
if "$topex" bench explore --worlds cave --planners topo --seeds 1-2 --time-limit 20 --jobs 2 \
     --out "$work/bench" >"$work/bench.log" 2>&1; then
  rows=$(wc -l <"$work/bench/results.csv")
  [ "$rows" -eq 3 ] || { echo "FAIL: results.csv has $rows lines, expected 3"; fail=1; }
  for f in report.md cave_explored.png cave_top_down.png runs/cave-topo-s1/summary.json runs/cave-topo-s2/summary.json; do
    [ -s "$work/bench/$f" ] || { echo "FAIL: benchmark folder lacks $f"; fail=1; }
  done
  grep -q "| topo | 2 |" "$work/bench/report.md" || { echo "FAIL: report lacks the topo row"; fail=1; }
  # Merged with a later file: its row replaces seed 2's, and a new planner's row is added.
  { head -1 "$work/bench/results.csv"
    echo "cave,topo,2,20,100,110,4000,0.5,7.5,,,15,0.7,0.75,0,false,time limit,1,2,3,9.5"
    echo "cave,frontier,1,20,90,95,4000,0.4,4.5,,,14,0.7,0.75,0,false,time limit,1,2,3,6"
  } >"$work/later.csv"
  if "$topex" bench report "$work/bench/results.csv" "$work/later.csv" --out "$work/merged" \
       >"$work/merged.log" 2>&1; then
    rows=$(wc -l <"$work/merged/results.csv")
    [ "$rows" -eq 4 ] || { echo "FAIL: merged results.csv has $rows lines, expected 4"; fail=1; }
    grep -q "^cave,topo,2,20,100," "$work/merged/results.csv" ||
      { echo "FAIL: the later row did not replace seed 2"; cat "$work/merged/results.csv"; fail=1; }
    grep -q "| frontier | 1 | 4.50 |" "$work/merged/report.md" ||
      { echo "FAIL: merged report lacks the frontier row"; cat "$work/merged/report.md"; fail=1; }
  else
    echo "FAIL: bench report failed:"; cat "$work/merged.log"; fail=1
  fi
  expect_exit2 "bench report: malformed file" "bench.log" bench report "$work/later.csv" \
    "$work/bench.log" --out "$work/merged2"
else
  echo "FAIL: bench explore failed:"; cat "$work/bench.log"; fail=1
fi
[ "$fail" -eq 0 ] && echo "cli: all checks passed"
exit "$fail"
