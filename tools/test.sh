#!/usr/bin/env bash
# The test suite as CI runs it: sets up if needed and builds, then a ThreadSanitizer pass (rt/
# and the pipelines), an AddressSanitizer + UBSan pass (the wire parsers, the operator controls,
# rt/), a fuzz smoke of every libFuzzer target on its seed corpus, and last the whole suite, whose
# ctest summary is the closing line. Non-zero exit when any part failed.
#
#   tools/test.sh                                everything (what .ci/run runs)
#   tools/test.sh --sanitize thread              only the ThreadSanitizer pass
#   tools/test.sh --sanitize address,undefined   only the AddressSanitizer + UBSan pass, with
#                                                the config loaders and the pipelines as well
#   tools/test.sh --fast                         only the plain suite
set -euo pipefail
cd "$(dirname "$0")/.."

mode=all
case "${1:-}" in
  "") ;;
  --fast) mode=fast ;;
  --sanitize)
    case "${2:-}" in
      thread) mode=tsan ;;
      address,undefined|undefined,address) mode=asan ;;
      *) echo "test.sh: --sanitize takes thread or address,undefined" >&2; exit 2 ;;
    esac ;;
  -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "test.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
esac

# Wall time of each part, printed before the suite runs: CI has a time budget to keep.
phase_start=$SECONDS
phases=()
phase_done() { phases+=("$1 $((SECONDS - phase_start)) s"); phase_start=$SECONDS; }

tools/setup.sh
phase_done "set-up and build"
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
jobs="$(nproc)"

tsan_targets=(test_rt test_daemon_staged_pipeline test_daemon_serial_pipeline
  test_daemon_graph_replica test_daemon_fc_link_thread test_daemon_network_sensor
  test_daemon_pipeline_checkpoint test_mapping_snapshots)
# Everything that parses untrusted bytes or text, and rt/: quick to build, so CI runs it.
asan_targets=(test_rt test_mavlink_codec test_mavlink_datagram_parser test_mavlink_vectors
  test_mavlink_signing test_mavlink_signing_key test_sensors_vlp16_packet test_sensors_vlp16_assembler
  test_sensors_scan_protocol test_fc_link test_fc_link_guards test_fc_udp test_fc_ned_enu
  test_daemon_operator_control test_daemon_control_socket)
# The pipelines and both config loaders pull in the whole core (PCL included), which took the
# full run's AddressSanitizer pass from about 5 to 11 minutes: the explicit --sanitize
# address,undefined adds them; the full run leaves the pipelines to the thread pass and the
# config loader to the fuzz smoke (fuzz_config, under ASan and UBSan).
asan_more_targets=(test_config test_daemon_config test_daemon_graph_replica
  test_daemon_staged_pipeline test_daemon_serial_pipeline test_explorer_state
  test_daemon_pipeline_checkpoint)

export TSAN_OPTIONS="suppressions=$PWD/tools/tsan.supp halt_on_error=1 ${TSAN_OPTIONS:-}"
export ASAN_OPTIONS="detect_leaks=1 ${ASAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp ${LSAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1 halt_on_error=1 ${UBSAN_OPTIONS:-}"

failed=()
# $1 sanitizers, $2 build dir, then the test targets; only their tests run (not the placeholders
# ctest keeps for the targets not built, nor the command-line script test of build/topex).
sanitized() {
  local sanitizers="$1" dir="$2"
  shift 2
  echo "test.sh: $sanitizers pass in $dir (${#@} test programs)"
  # -O1 -g1 (line tables only) rather than RelWithDebInfo's -O2 -g: the sanitizers' reports keep
  # file and line, and each object compiles in 0.6-0.7 of the time (ASan+UBSan test_codec.cpp
  # 19 -> 13 s, TSan staged_pipeline.cpp 11 -> 6.5 s), which was most of these two passes.
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTOPEX_SANITIZE="$sanitizers" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DTOPEX_BUILD_BENCH=OFF -DTOPEX_WERROR="$werror" >/dev/null &&
    cmake --build "$dir" -j"$jobs" --target "$@" >"$dir.log" 2>&1 &&
    ctest --test-dir "$dir" -E "NOT_BUILT|app_cli" --output-on-failure -j"$jobs" ||
    { echo "test.sh: $sanitizers pass FAILED (build log: $dir.log)"; failed+=("$sanitizers"); }
}

if [ "$mode" = all ] || [ "$mode" = tsan ]; then
  sanitized thread build-tsan "${tsan_targets[@]}"
  phase_done "thread sanitizer"
fi
if [ "$mode" = all ]; then
  sanitized address,undefined build-asan "${asan_targets[@]}"
  phase_done "address sanitizer"
fi
if [ "$mode" = asan ]; then
  sanitized address,undefined build-asan "${asan_targets[@]}" "${asan_more_targets[@]}"
fi
if [ "$mode" = all ]; then
  # 15 s per target, 10 s for the world-file targets (slow per input: Assimp, PCL, OctoMap).
  # A fixed seed, so that what a clean machine finds can be replayed (bench/fuzz.sh --seed 1).
  bench/fuzz.sh --seconds 15 --world-seconds 10 --seed 1 || failed+=("fuzz smoke")
  phase_done "fuzz smoke"
fi
if [ "$mode" = tsan ] || [ "$mode" = asan ]; then
  ((${#failed[@]} == 0))
  exit
fi

((${#phases[@]})) && echo "test.sh: took $(IFS=,; echo "${phases[*]}" | sed 's/,/, /g')"
status=0
(cd build && ctest --output-on-failure -j"$jobs") || status=$?
if ((${#failed[@]})); then
  # Repeated here because the fuzz log scrolled past long before the suite's summary.
  [[ " ${failed[*]} " == *" fuzz smoke "* && -s build-fuzz/findings.txt ]] &&
    sed 's/^/test.sh: fuzz: /' build-fuzz/findings.txt >&2
  echo "test.sh: also failed: ${failed[*]}" >&2
  status=1
fi
exit "$status"
