#!/usr/bin/env bash
# Builds maskbake (scripts/build.sh) and runs every benchmark of bench/ that exists, each under
# its own timeout and all under one time budget, writing each one's stdout and stderr into
# bench-results/ and printing a summary. Benchmarks print figures; none of them is a test.
#
# usage: bash scripts/bench.sh [--quick] [--no-build] [--only NAME]
#   --quick     small sizes: about 1.5 minutes of benchmarks (budget 230 s)
#   default     each benchmark at its own default size: about 10 minutes unloaded (budget 2000 s)
#   --no-build  use the binaries already in the build directory
#   --only NAME run one benchmark (e.g. bench_accuracy), under its own timeout alone
# bench_accuracy's CSV is plotted with gnuplot afterwards (scripts/plot_accuracy.sh).
# env: MB_BUILD_DIR (default build), MB_BENCH_OUT (default bench-results),
#      MB_BENCH_BUDGET (seconds for all benchmarks together; a cold build is extra).
set -uo pipefail
cd "$(dirname "$0")/.."

quick=0
build=1
only=""
while [ $# -gt 0 ]; do
    case "$1" in
        --quick) quick=1 ;;
        --no-build) build=0 ;;
        --only) [ $# -ge 2 ] || { echo "bench.sh: --only needs a name" >&2; exit 2; }; only=$2; shift ;;
        *) echo "usage: bash scripts/bench.sh [--quick] [--no-build] [--only NAME]" >&2; exit 2 ;;
    esac
    shift
done

build_dir="${MB_BUILD_DIR:-build}"
out="${MB_BENCH_OUT:-bench-results}"
if [ "$quick" = 1 ]; then budget="${MB_BENCH_BUDGET:-230}"; mode=quick; else budget="${MB_BENCH_BUDGET:-2000}"; mode=full; fi
mkdir -p "$out" || exit 4
scratch="$out/tmp"
rm -rf "$scratch"
mkdir -p "$scratch" || exit 4

if [ "$build" = 1 ]; then
    echo "== build (scripts/build.sh into $build_dir; log $out/build.log)"
    t0=$(date +%s.%N)
    if ! MB_BUILD_DIR="$build_dir" bash scripts/build.sh >"$out/build.log" 2>&1; then
        tail -n 20 "$out/build.log" >&2
        echo "bench.sh: build failed (see $out/build.log)" >&2
        exit 1
    fi
    printf '   built in %.1f s\n' "$(echo "$(date +%s.%N) - $t0" | bc)"
fi

# name | timeout (s) | quick arguments | full arguments | summary line patterns (grep -E)
# Arguments come from each benchmark's usage line; @TMP@ is a scratch directory under $out.
# Measured here (2 cores, shared): full runs of the benchmarks after bench_accuracy take about 60,
# 40, 4, 25, 24, 70, 150 and 90 s (bench_mesh_load and bench_e2e write a 4M-triangle OBJ first;
# bench_passes ran under a load of 10), bench_accuracy 140 CPU seconds (75 s on two idle cores, 8.5
# minutes at load average 12); quick runs about 100 s together. Timeouts leave headroom for a loaded
# machine and sum to about the full budget.
benchmarks=(
    "bench_accuracy|600|--quick --out $out|--out $out| yes .$|missed[*][*] .$|^Machine"
    "bench_ao|240|--triangles 300000 --size 256 --samples 32 --repeat 1||^. mb_bake|^best raw path|^ratio mb_bake|^check|^MISMATCH|^memory: peak"
    "bench_project|90|--triangles 300000 --size 256 --repeat 1||^. flip|^. ignore|^. keep|^check"
    "bench_mesh_load|120|500000 @TMP@|4000000 @TMP@|: raw read|mb_mesh_load|peak RSS"
    "bench_fixtures|30|200000|1000000 4000000|^sculpt"
    "bench_gltf|60|200000 @TMP@ 500000|1000000 @TMP@ 4020000|^mb_gltf_export .glb|^raw read|^mb_mesh_load .glb|^mb_mesh_load peak"
    "bench_pack_write|75|1024 @TMP@|4096 @TMP@|^png"
    "bench_passes|150|--size 256 --samples 16||^demo|^. ao |^. normal-variance |^. all signals "
    "bench_footprint|300|--seeds 1|--seeds 4|^worst"
    "bench_bvh|400|--triangles 300000 --sizes 256,512 --samples 16|--sizes 512,1024 --samples 16|^. robust|^. not robust|^MISMATCH"
    "bench_e2e|300|--triangles 300000 --sizes 256 --samples 8 --dir @TMP@|--dir @TMP@|^e2e: maskbake bake|^e2e: peak RSS|^e2e: at the end"
)

start=$(date +%s)
summary="$out/summary.txt"
{
    echo "maskbake benchmarks ($mode), $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "machine: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), nproc $(nproc), $(git rev-parse --short HEAD 2>/dev/null || echo 'no git')"
} >"$summary"
status=0
for entry in "${benchmarks[@]}"; do
    IFS='|' read -r name limit quick_args full_args patterns <<<"$entry"
    if [ -n "$only" ]; then
        [ "$name" = "$only" ] || continue
        budget=$((limit + 5))
    fi
    bin="$build_dir/bench/$name"
    if [ ! -f "bench/$name.c" ] || [ ! -x "$bin" ]; then
        echo "== $name: skipped (no bench/$name.c or no $bin)" | tee -a "$summary"
        continue
    fi
    left=$((budget - ($(date +%s) - start)))
    if [ "$left" -le 5 ]; then
        echo "== $name: skipped (only $left s of the $budget s budget left)" | tee -a "$summary"
        status=1
        continue
    fi
    [ "$left" -lt "$limit" ] && limit=$left
    if [ "$quick" = 1 ]; then args="$quick_args"; else args="$full_args"; fi
    args="${args//@TMP@/$scratch}"
    echo "== $name $args (timeout $limit s)"
    t0=$(date +%s.%N)
    # shellcheck disable=SC2086 # the arguments are word lists on purpose
    timeout --kill-after=5 "$limit" "$bin" $args >"$out/$name.txt" 2>"$out/$name.err"
    rc=$?
    secs=$(printf '%.1f' "$(echo "$(date +%s.%N) - $t0" | bc)")
    case $rc in
        0) verdict="ok" ;;
        124|137) verdict="TIMEOUT after $limit s"; status=1 ;;
        *) verdict="FAILED (exit $rc; see $out/$name.err)"; status=1 ;;
    esac
    {
        echo "== $name: $verdict, $secs s -> $out/$name.txt"
        IFS='|' read -ra pats <<<"$patterns"
        for p in "${pats[@]}"; do
            grep -E -- "$p" "$out/$name.txt" | sed 's/^/   /'
        done
    } | tee -a "$summary"
done
rm -rf "$scratch"
[ -f "$out/accuracy.csv" ] && bash scripts/plot_accuracy.sh "$out" | sed 's/^/   /'
echo "== all benchmarks: $(( $(date +%s) - start )) s (budget $budget s); summary in $summary" | tee -a "$summary"
exit $status
