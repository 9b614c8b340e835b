#!/usr/bin/env bash
# Throughput of `maskbake batch` in one run: 20 small jobs (the well fixture onto its low poly,
# 64x64 .. 160x160 AO bakes, 16 samples, each a different seed and size) baked as 20 separate
# `maskbake bake` processes one after another (the baseline), then by `maskbake batch -j 1`
# and `-j 2` (--force), then a fully cached rerun. Prints wall seconds, jobs per minute, CPU
# utilisation ((user + sys) / (wall x cores)) and the ratio to the baseline.
#
# usage: bash bench/batch_throughput.sh [--jobs N] [--out DIR]   (default 20 jobs, a temp dir)
# Needs the maskbake build in build/ (scripts/build.sh), or MASKBAKE=path/to/maskbake.
# Exit 0, 1 a run failed, 2 usage.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
jobs=20 out=""
while [ $# -gt 0 ]; do
    case "$1" in
        --jobs) jobs=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        *) echo "usage: bash bench/batch_throughput.sh [--jobs N] [--out DIR]" >&2; exit 2 ;;
    esac
done
M=${MASKBAKE:-$PWD/build/maskbake} # MASKBAKE=path measures another build (an older version)
[ -x "$M" ] || { echo "build maskbake first (scripts/build.sh)" >&2; exit 1; }
[ -n "$out" ] || { out=$(mktemp -d); trap 'rm -rf "$out"' EXIT; }
mkdir -p "$out/jobs"
cp fixtures/well/low.obj fixtures/well/high.ply "$out/"
list=""
for i in $(seq "$jobs"); do
    size=$((64 + 32 * (i % 4)))
    cat >"$out/jobs/j$i.json" <<JSON
{"low": "../low.obj", "high": "../high.ply", "out": "../out/j$i", "size": $size, "samples": 16, "seed": $i,
 "channels": {"metallic": 0}, "outputs": ["mask", "orm", "gltf"]}
JSON
    list="$list${list:+, }\"jobs/j$i.json\""
done
echo "{\"jobs\": [$list]}" >"$out/manifest.json"
cores=$(nproc)

# measure LABEL CMD... : runs CMD, prints its wall seconds, jobs/min and CPU use; sets $wall.
baseline=""
measure() {
    local label=$1 t0 t1 c0 c1
    shift
    read -r c0 < <(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1 || [ "$label" = cached ] || { echo "$label: a run failed" >&2; exit 1; }
    t1=$(date +%s.%N)
    read -r c1 < <(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
    wall=$(echo "$t1 - $t0" | bc -l)
    local cpu
    cpu=$(echo "($c1 - $c0) / $(getconf CLK_TCK)" | bc -l)
    [ -n "$baseline" ] || baseline=$wall
    printf '%-30s %8.2f s %8.1f jobs/min  CPU %5.1f%%  %5.2fx the separate processes\n' "$label" "$wall" \
        "$(echo "60 * $jobs / $wall" | bc -l)" "$(echo "100 * $cpu / ($wall * $cores)" | bc -l)" \
        "$(echo "$baseline / $wall" | bc -l)"
}
separate() {
    for i in $(seq "$jobs"); do "$M" bake --job "$out/jobs/j$i.json" --force --quiet || return 1; done
}
echo "maskbake batch throughput: $jobs jobs, $cores cores, $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
measure "separate bake processes" separate
measure "batch -j 1 --force" "$M" batch "$out/manifest.json" -j 1 --force
measure "batch -j 2 --force" "$M" batch "$out/manifest.json" -j 2 --force
measure "batch -j 2 (all cached)" "$M" batch "$out/manifest.json" -j 2
python3 -c 'import json,sys; s=[j["status"] for j in json.load(open(sys.argv[1]))["jobs"]]; sys.exit(0 if set(s)=={"cached"} else 1)' \
    "$out/batch.json" || { echo "the rerun was not all cached" >&2; exit 1; }
printf 'fully cached rerun of %s jobs: %.3f s (goal < 1 s)\n' "$jobs" "$wall"
