#!/usr/bin/env bash
# What each --quality preset (and a few adaptive targets) costs and buys on one mesh pair: every
# bake's AO rays, bake-stage and whole-process seconds, peak RSS, and its AO error against a
# converged reference shared by all of them (the mean of two `--quality reference` bakes with
# seeds 1 and 2; half their RMS difference is the reference's own error). Prints Markdown.
#
# usage: bash bench/quality_presets.sh [--low LOW --high HIGH] [--size N] [--threads N]
#            [--runs "draft production default ao-error=0.02 ..."] [--ref-quality Q]
#            [--out DIR] [--timeout S] [--reuse-ref]
#   default   the demo sculpt (fixtures/demo), 512 x 512, 2 threads, runs draft, default (64
#             samples), production and adaptive 0.02 and 0.01 with production's 2 x 2,
#             reference preset as the reference; report in bench-results/quality/presets.md
#   --runs    words: a preset name, `default` (no --quality), or ao-error=E[,ss=K] (adaptive
#             sobol with --supersample K, default 1)
#   --timeout S  seconds allowed per bake (default 1800); a bake over it fails the run
#   --reuse-ref  keep DIR/ref and DIR/ref2 from an earlier run with the same inputs
# Errors are over covered texels (coverage.exr = 1), not the padding. Seconds are noisy on a
# shared machine (the report prints the load average); rays and errors are exact.
# Exit: 0 done, 1 a step failed, 2 usage.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1

usage() { echo "usage: bash bench/quality_presets.sh [--low L --high H] [--size N] [--threads N] [--runs LIST] [--ref-quality Q] [--out DIR] [--timeout S] [--reuse-ref]" >&2; exit 2; }

low=fixtures/demo/low.obj high=fixtures/demo/high.ply size=512 threads=2 out=bench-results/quality
runs="draft default production ao-error=0.02,ss=2 ao-error=0.01,ss=2" ref_quality=reference limit=1800
reuse=0
while [ $# -gt 0 ]; do
    if [ "$1" = --reuse-ref ]; then
        reuse=1
        shift
        continue
    fi
    [ $# -ge 2 ] || usage
    case "$1" in
        --low) low=$2 ;; --high) high=$2 ;; --size) size=$2 ;; --threads) threads=$2 ;;
        --runs) runs=$2 ;; --ref-quality) ref_quality=$2 ;; --out) out=$2 ;; --timeout) limit=$2 ;;
        *) usage ;;
    esac
    shift 2
done
maskbake=build/maskbake
[ -x "$maskbake" ] || { echo "quality_presets: $maskbake missing: run scripts/build.sh" >&2; exit 1; }
command -v oiiotool >/dev/null || { echo "quality_presets: oiiotool missing (scripts/setup.sh installs it)" >&2; exit 1; }
mkdir -p "$out" || exit 1

# bake NAME ARGS...: one bake into $out/NAME, timed with /usr/bin/time (whole process, peak RSS).
bake() {
    local name=$1
    shift
    rm -rf "${out:?}/$name"
    echo "quality_presets: $name: $*" >&2
    if ! /usr/bin/time -f "%e %M" -o "$out/$name.time" timeout "$limit" nice -n 10 "$maskbake" bake \
        --low "$low" --high "$high" --size "$size" --threads "$threads" --outputs mask --channels-exr \
        --metallic 0 --out "$out/$name" "$@" >"$out/$name.log" 2>&1; then
        echo "quality_presets: $name failed (see $out/$name.log)" >&2
        exit 1
    fi
}

# err A B: "rmse max" of A - B over covered texels (the reference's coverage). The difference
# is scaled by 1000 before squaring: --printstats prints 6 decimals.
err() {
    local stats
    stats=$(oiiotool "$1" --ch 0 "$2" --ch 0 --sub --abs --mulc 1000 "$out/ref/coverage.exr" --ch 0 --mul --dup --mul \
        --printstats 2>&1 | grep -E "Stats (Avg|Max)") || return 1
    local cov
    cov=$(oiiotool "$out/ref/coverage.exr" --ch 0 --printstats | sed -n 's/.*Stats Avg: *\([0-9.e+-]*\).*/\1/p')
    local ms mx
    ms=$(echo "$stats" | sed -n 's/.*Stats Avg: *\([0-9.e+-]*\).*/\1/p')
    mx=$(echo "$stats" | sed -n 's/.*Stats Max: *\([0-9.e+-]*\).*/\1/p')
    python3 -c "import math,sys; print('%.5f %.4f' % (math.sqrt(float(sys.argv[1]) / float(sys.argv[2])) / 1000, math.sqrt(float(sys.argv[3])) / 1000))" "$ms" "$cov" "$mx"
}

# The shared reference: two seeds of the reference quality, averaged.
if [ "$reuse" = 0 ] || [ ! -f "$out/ref/report.json" ] || [ ! -f "$out/ref2/report.json" ]; then
    bake ref --quality "$ref_quality" --seed 1
    bake ref2 --quality "$ref_quality" --seed 2
fi
oiiotool "$out/ref/ao.exr" --ch 0 "$out/ref2/ao.exr" --ch 0 --add --mulc 0.5 -o "$out/ref_mean.exr" || exit 1
read -r ref_diff _ < <(err "$out/ref/ao.exr" "$out/ref2/ao.exr") || exit 1

row() { # name label
    local r="$out/$1/report.json"
    python3 - "$r" "$out/$1.time" "$2" "$3" "$4" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
wall, rss = open(sys.argv[2]).read().split()[-2:]
o, a = r["options"], r.get("adaptive")
cov = r["covered_texels"] - r["miss_texels"]
spp = "%s x %dx%d" % ("E %s" % a["ao_error"] if a else o["samples"], o["supersample"], o["supersample"])
print("| %s | %s | %.2fM | %.0f | %.1f | %.1f | %d | %s | %s |" % (sys.argv[3], spp, r["rays"]["ao"] / 1e6,
      r["rays"]["ao"] / cov, r["seconds"]["bake"], float(wall), int(rss) // 1024, sys.argv[4], sys.argv[5]))
PY
}

{
    echo "## Quality presets: $(basename "$low") onto $(basename "$high"), ${size}x${size}, $threads threads"
    echo
    echo "Errors against the mean of two \`--quality $ref_quality\` bakes (seeds 1, 2) over covered texels;"
    echo "that reference's own RMSE is about $(python3 -c "print('%.5f' % ($ref_diff / 2))")."
    echo
    echo "| run | samples x sub-positions | AO rays | rays/texel | bake s | whole process s | peak RSS MB | RMSE | max error |"
    echo "|---|---|---:|---:|---:|---:|---:|---:|---:|"
    row ref "$ref_quality (seed 1; the reference is it and seed 2)" "-" "-"
    for run in $runs; do
        name=${run//[=,]/_}
        case "$run" in
            default) bake "$name" --seed 1 ;;
            ao-error=*)
                spec=${run#ao-error=}
                e=${spec%%,*} ss=1
                case "$spec" in *,ss=*) ss=${spec#*,ss=} ;; esac
                bake "$name" --seed 1 --ao-error "$e" --supersample "$ss" ;;
            *) bake "$name" --seed 1 --quality "$run" ;;
        esac
        read -r e m < <(err "$out/$name/ao.exr" "$out/ref_mean.exr") || exit 1
        row "$name" "$run" "$e" "$m"
    done
    echo
    echo "Load average at the end: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) CPUs."
} | tee "$out/presets.md"
