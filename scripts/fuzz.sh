#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS] [TARGET...] - builds the libFuzzer targets of fuzz/ with clang
# (ASan + UBSan, the whole library instrumented) into build-fuzz/ (or $MB_BUILD_DIR) and runs
# each target (all of fuzz/targets.cmake by default) for SECONDS (default 30), one at a time
# under `nice -n 19`. Prints executions and exec/s per target and exits 1 when any target
# crashed, leaked, hit undefined behaviour, broke its contract, timed out or ran out of memory;
# the input is then in build-fuzz/artifacts/TARGET/ (see NOTES-fuzz.md: it becomes a file in
# tests/regressions/TARGET/).
# Each target starts from its corpus build-fuzz/corpus/TARGET/ (kept between runs, grown by
# libFuzzer), the committed seeds fuzz/seeds/TARGET/, the seeds mb_fuzz_seeds generates from the
# fixtures, and the inputs of tests/regressions/TARGET/.
# Environment: MB_FUZZ_RUNS=N stops each target after N executions when that comes before
# SECONDS (the documented long run: MB_FUZZ_RUNS=1000000 scripts/fuzz.sh 1800),
# MB_FUZZ_KEEP_GOING=1 runs each target in libFuzzer's fork mode, which records every failing
# input and goes on (to look past a known bug; slower; -runs does not apply),
# MB_FUZZ_MAX_LEN (default 16384 bytes per input), MB_FUZZ_JOBS build jobs (2),
# MB_FUZZ_CMAKE_ARGS extra cmake arguments (e.g. a ccache launcher).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=30
if [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
[ "$seconds" -gt 0 ] || { echo "fuzz: SECONDS must be positive" >&2; exit 2; }
build_dir="${MB_BUILD_DIR:-build-fuzz}"
case "$build_dir" in /*) ;; *) build_dir="$root/$build_dir" ;; esac
max_len="${MB_FUZZ_MAX_LEN:-16384}"

bash scripts/setup.sh --fuzz
start=$SECONDS
# shellcheck disable=SC2086
CC=clang CXX=clang++ nice -n 19 cmake -S . -B "$build_dir" -DMB_FUZZ=ON -DMB_BUILD_TESTS=OFF \
  -DMB_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo ${MB_FUZZ_CMAKE_ARGS:-} >/dev/null
nice -n 19 cmake --build "$build_dir" -j "${MB_FUZZ_JOBS:-2}"
echo "fuzz: built in $((SECONDS - start)) s"

# The target list is fuzz/targets.cmake's, one "list(APPEND MB_FUZZ_TARGETS name)" a line.
mapfile -t all_targets < <(sed -n 's/^list(APPEND MB_FUZZ_TARGETS \([A-Za-z0-9_]*\)).*/\1/p' fuzz/targets.cmake)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [ -x "$build_dir/fuzz/fuzz_$t" ] || { echo "fuzz: no target '$t' (known: ${all_targets[*]})" >&2; exit 2; }
done

seeds="$build_dir/seeds"
rm -rf "$seeds"
# OpenMesh reports every non-manifold face it re-adds on stderr: keep that out of the way.
"$build_dir/fuzz/mb_fuzz_seeds" "$root" "$seeds" 2>"$build_dir/seeds.log" ||
  { cat "$build_dir/seeds.log" >&2; echo "fuzz: mb_fuzz_seeds failed" >&2; exit 1; }

# intercept_tls_get_addr=0: as in scripts/sanitize.sh (dynamic TLS of the dlopen'd OpenImageIO
# module's libraries crashes LeakSanitizer's tracer otherwise).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1:intercept_tls_get_addr=0:${MB_ASAN_EXTRA:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export OMP_WAIT_POLICY=passive OMP_NUM_THREADS=1
# Input files go to memory (/dev/shm) when it is there: a write then costs no disk I/O.
if [ -d /dev/shm ] && [ -w /dev/shm ]; then
  MB_FUZZ_TMP=$(mktemp -d /dev/shm/maskbake-fuzz.XXXXXX)
else
  MB_FUZZ_TMP=$(mktemp -d "$build_dir/tmp.XXXXXX")
fi
export MB_FUZZ_TMP
trap 'rm -rf "$MB_FUZZ_TMP"' EXIT

summary="$build_dir/fuzz-summary.txt"
printf '%-12s %8s %12s %9s %8s  %s\n' target seconds executions exec/s corpus result >"$summary"
failed=0
for t in "${targets[@]}"; do
  corpus="$build_dir/corpus/$t"
  artifacts="$build_dir/artifacts/$t"
  mkdir -p "$corpus" "$artifacts" "$seeds/$t"
  # Regression inputs seed the run too.
  if [ -d "tests/regressions/$t" ]; then
    find "tests/regressions/$t" -maxdepth 1 -type f ! -name 'README*' -exec cp {} "$seeds/$t/" \;
  fi
  dirs=("$corpus" "$seeds/$t")
  [ -d "fuzz/seeds/$t" ] && dirs+=("fuzz/seeds/$t")
  opts=(-max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048
        -print_final_stats=1 -artifact_prefix="$artifacts/")
  keep_going=0
  if [ "${MB_FUZZ_KEEP_GOING:-0}" = 1 ]; then
    keep_going=1
    opts+=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  elif [ -n "${MB_FUZZ_RUNS:-}" ]; then
    opts+=(-runs="$MB_FUZZ_RUNS")
  fi
  [ -f "fuzz/dict/$t.dict" ] && opts+=(-dict="fuzz/dict/$t.dict")
  log="$build_dir/fuzz-$t.log"
  echo "fuzz: $t for $seconds s (log $log)"
  status=0
  t0=$SECONDS
  touch "$artifacts/.started"
  timeout --signal=TERM --kill-after=30 $((seconds + 300)) \
    nice -n 19 "$build_dir/fuzz/fuzz_$t" "${opts[@]}" "${dirs[@]}" >"$log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  # Fork mode's parent prints "#N: cov: ... exec/s R oom/timeout/crash: ..." lines instead.
  if [ $keep_going -eq 1 ]; then
    last=$(grep -E '^#[0-9]+: cov:' "$log" | tail -1 || true)
    execs=$(echo "$last" | sed -n 's/^#\([0-9]*\):.*/\1/p')
    rate=$(echo "$last" | sed -n 's/.* exec\/s \([0-9]*\) .*/\1/p')
  fi
  # On a crash libFuzzer prints no final stats: take the last status line's count instead.
  if [ -z "$execs" ]; then
    execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#' || true)
    rate="?"
  fi
  units=$(find "$corpus" -type f | wc -l)
  found=$(find "$artifacts" -type f -newer "$artifacts/.started" ! -name '.*' | wc -l)
  result=ok
  if [ $keep_going -eq 1 ] && [ "$found" -gt 0 ]; then
    [ "$status" -ne 0 ] || status=1
    result="FAILED: $found failing inputs in $artifacts"
  fi
  if [ "$status" -ne 0 ]; then
    failed=1
    artifact=$(grep -oE "Test unit written to [^ ]+" "$log" | tail -1 | sed 's/Test unit written to //' || true)
    [ "$found" -gt 0 ] && [ $keep_going -eq 1 ] || result="FAILED (exit $status) ${artifact:-see $log}"
    grep -E "ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error|fuzz contract violated|SUMMARY" "$log" | head -5 >&2 || true
  fi
  printf '%-12s %8s %12s %9s %8s  %s\n' "$t" "$((SECONDS - t0))" "${execs:-0}" "${rate:-?}" "$units" "$result" >>"$summary"
done
cat "$summary"
echo "fuzz: total $((SECONDS - start)) s, $([ $failed -eq 0 ] && echo "no crash" || echo "CRASHES: see above")"
exit $failed
