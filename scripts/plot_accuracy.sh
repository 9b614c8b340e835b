#!/usr/bin/env bash
# Plots DIR/accuracy.csv (from bench_accuracy) into DIR/accuracy_seconds.png and
# DIR/accuracy_rays.png with gnuplot; skips with a message when gnuplot is missing.
# usage: bash scripts/plot_accuracy.sh [DIR]   (default bench-results)
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
dir="${1:-bench-results}"
[ -f "$dir/accuracy.csv" ] || { echo "plot_accuracy.sh: $dir/accuracy.csv missing" >&2; exit 1; }
if ! command -v gnuplot >/dev/null 2>&1; then
    echo "plot_accuracy.sh: gnuplot not installed (bash scripts/setup.sh installs gnuplot-nox); no plot"
    exit 0
fi
gnuplot -e "csv='$dir/accuracy.csv'; out='$dir'" bench/accuracy.gp || { echo "plot_accuracy.sh: gnuplot failed" >&2; exit 1; }
