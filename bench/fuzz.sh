#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan) into build-fuzz/ and runs each
# for N seconds on a copy of its committed seed corpus, then prints per target the executions,
# executions per second, new corpus entries and findings (crash, leak, timeout or OOM inputs).
# Exits 1 if any target found something; the reproducers stay under build-fuzz/runs/<target>/.
#
#   bench/fuzz.sh [--seconds N] [--world-seconds M] [--seed S] [targets...]
#       (default: 60 s each, every target; M, default N, for the three fuzz_world_* targets;
#        S, libFuzzer's random seed, default a new one each run: a fixed seed makes a run
#        replayable, the inputs tried being the same up to where the time runs out)
#
# Every finding is also summarised in build-fuzz/findings.txt (target, file, the error lines and,
# for a small input, the input itself in base64), which outlives a build machine's log scroll.
#
# Replay a finding:  build-fuzz/<target> build-fuzz/runs/<target>/artifacts/crash-...
set -euo pipefail
cd "$(dirname "$0")/.."

all_targets=(fuzz_mavlink_frame fuzz_mavlink_signing fuzz_config fuzz_vlp16 fuzz_scan_chunks
  fuzz_world_mesh fuzz_world_pcd fuzz_world_octomap)
seconds=60
world_seconds=""
seed=""
targets=()
while (($#)); do
  case "$1" in
    --seconds)
      [[ $# -ge 2 && "$2" =~ ^[0-9]+$ && "$2" -gt 0 ]] || { echo "fuzz.sh: --seconds needs a positive integer" >&2; exit 2; }
      seconds="$2"; shift 2 ;;
    --world-seconds)
      [[ $# -ge 2 && "$2" =~ ^[0-9]+$ && "$2" -gt 0 ]] || { echo "fuzz.sh: --world-seconds needs a positive integer" >&2; exit 2; }
      world_seconds="$2"; shift 2 ;;
    --seed)
      [[ $# -ge 2 && "$2" =~ ^[0-9]+$ && "$2" -gt 0 ]] || { echo "fuzz.sh: --seed needs a positive integer" >&2; exit 2; }
      seed="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *)
      [[ " ${all_targets[*]} " == *" $1 "* ]] || { echo "fuzz.sh: unknown target $1 (have: ${all_targets[*]})" >&2; exit 2; }
      targets+=("$1"); shift ;;
  esac
done
((${#targets[@]})) || targets=("${all_targets[@]}")

command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found (tools/setup.sh installs clang and libclang-rt-14-dev)" >&2; exit 2; }

build=build-fuzz
# Last, so it wins over a suppressions file the caller set (tools/test.sh sets the suite's).
export LSAN_OPTIONS="${LSAN_OPTIONS:-} suppressions=$PWD/fuzz/lsan.supp"
cmake -S fuzz -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" --target "${targets[@]}" -j2 >/dev/null

findings_total=0
rows=()
summary="$build/findings.txt"
: >"$summary"
for t in "${targets[@]}"; do
  run="$build/runs/$t"
  rm -rf "$run"
  mkdir -p "$run/corpus" "$run/artifacts"
  cp -R "fuzz/corpus/$t/." "$run/corpus/"
  before=$(find "$run/corpus" -type f | wc -l)
  t_seconds=$seconds
  [[ $t == fuzz_world_* && -n $world_seconds ]] && t_seconds=$world_seconds
  args=(-max_total_time="$t_seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$run/artifacts/")
  [ -f "fuzz/$t.dict" ] && args+=(-dict="fuzz/$t.dict")
  [ -n "$seed" ] && args+=(-seed="$seed")
  # Record streams need room for a rotation of packets; world files stay small so that one
  # input costs milliseconds.
  case "$t" in
    fuzz_vlp16) args+=(-max_len=65536) ;;
    fuzz_scan_chunks) args+=(-max_len=32768) ;;
    fuzz_world_*) args+=(-max_len=24576) ;;
  esac
  echo "fuzz.sh: $t for ${t_seconds} s ..." >&2
  rc=0
  start=$SECONDS
  "$build/$t" "${args[@]}" "$run/corpus" >"$run/log.txt" 2>&1 || rc=$?
  final_stat() { sed -n "s/^stat::$1: *//p" "$run/log.txt" | tail -1; }
  execs=$(final_stat number_of_executed_units)
  rate=$(final_stat average_exec_per_sec)
  elapsed=$((SECONDS - start))  # shorter than asked when a finding stopped the run
  after=$(find "$run/corpus" -type f | wc -l)
  findings=$(find "$run/artifacts" -type f | wc -l)
  # A crash ends the run before the final stats: count it from the artifacts and the exit code.
  if ((rc != 0 && findings == 0)); then findings=1; fi
  findings_total=$((findings_total + findings))
  rows+=("$(printf '%-22s %8s %12s %10s %12s %9s' "$t" "$elapsed" "${execs:-?}" "${rate:-?}" \
    "$((after - before))" "$findings")")
  if ((findings > 0)); then
    echo "fuzz.sh: $t: finding(s) in $run/artifacts (log: $run/log.txt)" >&2
    grep -m3 -E "ERROR: |runtime error|==ERROR|deadly signal|uncaught exception" "$run/log.txt" >&2 || true
    {
      echo "$t: exit $rc after ${elapsed} s${seed:+ (seed $seed)}; log $run/log.txt"
      grep -m6 -E "ERROR: |runtime error|==ERROR|deadly signal|uncaught exception|SUMMARY|#[0-9]+ 0x.* in " \
        "$run/log.txt" | sed 's/^/    /' || true
      for a in "$run/artifacts"/*; do
        [ -f "$a" ] || continue
        size=$(stat -c %s "$a")
        echo "  $(basename "$a") ($size bytes)"
        if ((size <= 3072)); then base64 -w 100 "$a" | sed 's/^/    /'; fi
      done
    } >>"$summary"
  fi
done

printf '%-22s %8s %12s %10s %12s %9s\n' target seconds executions execs/s new_entries findings
printf '%s\n' "${rows[@]}"
((findings_total == 0)) || exit 1
