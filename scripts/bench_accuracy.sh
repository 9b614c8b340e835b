#!/usr/bin/env bash
# What accuracy costs in time: builds maskbake (scripts/build.sh), runs bench_accuracy under a
# timeout and plots its CSV with gnuplot (Debian's gnuplot-nox, installed by scripts/setup.sh).
#
# usage: bash scripts/bench_accuracy.sh [--quick] [--no-build]
#   --quick     48x48, 16..1024 samples: under a minute on 2 shared cores (timeout 180 s)
#   default     64x64, 16..4096 samples: a few minutes (timeout 900 s)
# Writes, in bench-results/ (MB_BENCH_OUT): accuracy.md (the Markdown tables), accuracy.csv,
# accuracy_knobs.csv, accuracy_seconds.png and accuracy_rays.png (log-log RMSE against bake
# seconds and against rays per texel, one line per sampler). env: MB_BUILD_DIR (build).
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1

quick=0
build=1
for arg in "$@"; do
    case "$arg" in
        --quick) quick=1 ;;
        --no-build) build=0 ;;
        *) echo "usage: bash scripts/bench_accuracy.sh [--quick] [--no-build]" >&2; exit 2 ;;
    esac
done
build_dir="${MB_BUILD_DIR:-build}"
out="${MB_BENCH_OUT:-bench-results}"
mkdir -p "$out" || exit 4
if [ "$build" = 1 ]; then
    MB_BUILD_DIR="$build_dir" bash scripts/build.sh >"$out/build.log" 2>&1 ||
        { tail -n 20 "$out/build.log" >&2; echo "bench_accuracy.sh: build failed" >&2; exit 1; }
fi
bin="$build_dir/bench/bench_accuracy"
[ -x "$bin" ] || { echo "bench_accuracy.sh: $bin missing (build first)" >&2; exit 1; }
if [ "$quick" = 1 ]; then args=(--quick); limit=180; else args=(); limit=900; fi
timeout --kill-after=5 "$limit" "$bin" "${args[@]}" --out "$out" >"$out/accuracy.md" 2>"$out/accuracy.err"
rc=$?
if [ $rc -ne 0 ]; then
    tail -n 5 "$out/accuracy.err" >&2
    [ $rc -eq 124 ] && echo "bench_accuracy.sh: timed out after $limit s" >&2
    exit 1
fi
bash scripts/plot_accuracy.sh "$out" || exit 1
echo "bench_accuracy.sh: $out/accuracy.md, $out/accuracy.csv, $out/accuracy_seconds.png, $out/accuracy_rays.png"
