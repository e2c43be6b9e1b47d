#!/usr/bin/env bash
# Checkpoint and resume figures (issue 6, docs/checkpoint.md): topexd flies the simulated cave
# for SECONDS with a state folder (a checkpoint every daemon.checkpoint_period_s, 5 s by
# default, and one at the clean stop), then is started again on the same folder for
# RESUME_SECONDS. Prints what the stats of both runs say: checkpoints written, their size and
# write time, the resume's load and restore time, and what came back.
#
#   bench/checkpoint.sh [SECONDS] [OUT_DIR] [PIPELINE] [RESUME_SECONDS]
#
# Defaults: 300 s, runs/checkpoint, staged, 20 s. Needs build/topexd (or TOPEXD=path) and
# Debian's /usr/bin/python3 for the summary.
set -euo pipefail

seconds="${1:-300}"
out="${2:-runs/checkpoint}"
pipeline="${3:-staged}"
resume_seconds="${4:-20}"
topexd="${TOPEXD:-build/topexd}"

rm -rf "$out"
mkdir -p "$out/state"
common=(--sensor sim --world cave --pipeline "$pipeline" --fc-bind 127.0.0.1:0
  --control-socket "$out/control.sock" --state-dir "$out/state")

echo "checkpoint.sh: $seconds s on the cave ($pipeline), state in $out/state"
"$topexd" "${common[@]}" --duration "$seconds" --stats "$out/run.json" 2>"$out/run.log"
echo "checkpoint.sh: resuming for $resume_seconds s"
"$topexd" "${common[@]}" --duration "$resume_seconds" --stats "$out/resume.json" 2>"$out/resume.log"

/usr/bin/python3 - "$out" <<'EOF'
import json, os, sys
out = sys.argv[1]
run = json.load(open(os.path.join(out, "run.json")))
res = json.load(open(os.path.join(out, "resume.json")))
c = run["checkpoint"]
print(f"mission: {run['run_s']:.0f} s, known volume {run['exploration']['known_volume_m3']:.0f} m³, "
      f"graph {run['exploration']['graph']['nodes']} nodes, coverage {100 * run['exploration']['coverage']:.1f} %")
print(f"checkpoints: {c['written']} written, {c['failed']} failed, {c['superseded']} superseded; "
      f"last {c['last_bytes'] / 1e6:.2f} MB; write (serialise + write + fsync + rename + fsync dir) "
      f"mean {c['mean_write_ms']:.1f} ms, max {c['max_write_ms']:.1f} ms, last {c['last_write_ms']:.1f} ms")
for name in ("ingest", "polyhedron", "der", "graph", "planning"):
    st = run["stages"].get(name)
    if st:
        print(f"  stage {name}: p50 {st['p50_ms']:.2f} p99 {st['p99_ms']:.2f} max {st['max_ms']:.2f} ms, "
              f"{st['misses']} misses")
r = res["checkpoint"]["resume"]
e = res["exploration"]
print(f"resume: loaded {r['bytes'] / 1e6:.2f} MB in {r['load_ms']:.0f} ms (read, checksum, parse, hulls), "
      f"restored into the pipeline in {r['restore_ms']:.0f} ms; {e['graph_nodes_at_start']} nodes, "
      f"{e['known_volume_at_start_m3']:.0f} m³ at start -> {e['known_volume_m3']:.0f} m³ after "
      f"{res['run_s']:.0f} s; vehicle from {[round(x, 1) for x in e['start_position']]}")
EOF
