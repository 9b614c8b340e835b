#!/usr/bin/env bash
# Blender 3.4 Cycles and maskbake side by side: bakes the same high poly onto the same low poly
# with both tools in one run (Cycles: CPU, AO bake selected-to-active, the same AO distance and
# cage extrusion, adaptive sampling off and Cycles' default; maskbake: its default sampler,
# writing the AO map alone with `--outputs ao`, since Blender's bake makes only that) and
# writes a Markdown report: whole-process and bake-call seconds, peak memory, each tool's RMSE
# against its own converged bake, and the RMSE between the two converged bakes.
#
# usage: bash bench/blender_side_by_side.sh [--quick] [--low LOW.obj --high HIGH.obj|.ply]
#            [--suzanne LEVEL] [--size N] [--samples "16 64 256"] [--ref N] [--ao-distance D]
#            [--cage-extrusion E] [--threads N] [--out DIR] [--no-build]
#            [--maskbake-args "ARGS"] [--reuse-blender DIR] [--pairs N]
#   default   the demo sculpt (fixtures/demo: 200k triangles onto 1,200), 512 x 512,
#             samples 16 64 256, converged references at 4096 samples, AO distance 0.25,
#             cage extrusion 0.15 (Suzanne: 0.5 and 0.05), 2 threads; report in
#             bench-results/blender/side_by_side.md
#   --quick   256 x 256, samples 16 64, references at 1024 (a few minutes on 2 cores)
#   --suzanne LEVEL  first generates Blender's Suzanne at subdivision LEVEL with cloud
#             displacement (6: about 4M triangles, a 486 MB OBJ: never commit it) onto a
#             smart-UV level-1 low poly (bench/blender_make_suzanne.py), and bakes that
#   --maskbake-args "ARGS"  extra flags for every maskbake bake (e.g. "--projection cage-first")
#   --reuse-blender DIR  takes the Blender bakes of an earlier run's DIR/blender (same meshes,
#             size and samples, checked against its blender.json) instead of baking again, to
#             compare maskbake settings against one Blender run
#   --pairs N  times only, for the speed ratio on a VM whose speed drifts: N pairs, each a
#             fresh Blender process baking the first of --samples with adaptive sampling off,
#             then maskbake at the same count, one right after the other; prints each pair's
#             whole-process seconds and ratio and the median ratio (DIR/pairs.md). The error
#             side of "equal error" comes from a full run.
# Exit: 0 done, 1 a step failed, 2 usage, 77 skipped (blender is not installed).
# Needs: blender (Debian 12: `apt-get install blender`, about 110 MB to download) with numpy
# in its Python (python3-numpy), /usr/bin/time, and the maskbake build (scripts/build.sh).
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1

usage() { echo "usage: bash bench/blender_side_by_side.sh [--quick] [--low L --high H] [--suzanne LEVEL] [--size N] [--samples LIST] [--ref N] [--ao-distance D] [--cage-extrusion E] [--threads N] [--out DIR] [--no-build] [--maskbake-args ARGS] [--reuse-blender DIR] [--pairs N]" >&2; exit 2; }

low=fixtures/demo/low.obj high=fixtures/demo/high.ply suzanne="" size=512 samples="16 64 256" ref=4096
ao_distance="" extrusion="" threads=2 out=bench-results/blender build=1 maskbake_args="" reuse="" pairs=0
while [ $# -gt 0 ]; do
    case "$1" in
        --quick) size=256 samples="16 64" ref=1024; shift ;;
        --no-build) build=0; shift ;;
        --low|--high|--suzanne|--size|--samples|--ref|--ao-distance|--cage-extrusion|--threads|--out|--maskbake-args|--reuse-blender|--pairs)
            [ $# -ge 2 ] || usage
            case "$1" in
                --low) low=$2 ;; --high) high=$2 ;; --suzanne) suzanne=$2 ;; --size) size=$2 ;;
                --samples) samples=$2 ;; --ref) ref=$2 ;; --ao-distance) ao_distance=$2 ;;
                --cage-extrusion) extrusion=$2 ;; --threads) threads=$2 ;; --out) out=$2 ;;
                --maskbake-args) maskbake_args=$2 ;; --reuse-blender) reuse=$2 ;; --pairs) pairs=$2 ;;
            esac
            shift 2 ;;
        *) usage ;;
    esac
done
case "$pairs" in ''|*[!0-9]*) usage ;; esac

# The demo's high poly lies within about 0.1 of its low poly (diagonal 3.6); Suzanne's within
# a few hundredths (the issue's measurements used 0.5 and 0.05).
if [ -n "$suzanne" ]; then : "${ao_distance:=0.5}" "${extrusion:=0.05}"; else : "${ao_distance:=0.25}" "${extrusion:=0.15}"; fi

. bench/blender_lib.sh
bench_need_blender blender_side_by_side.sh "it bakes with Blender"
[ -x /usr/bin/time ] || { echo "blender_side_by_side.sh: /usr/bin/time is missing (apt-get install time)" >&2; exit 1; }
bench_setup blender_side_by_side.sh "$out" side_by_side.log "$build"

if [ -n "$suzanne" ]; then
    echo "== generating Suzanne level $suzanne into $out/suzanne"
    blender -b --factory-startup -noaudio -P bench/blender_make_suzanne.py -- --level "$suzanne" --out "$out/suzanne" >>"$log" 2>&1 ||
        { echo "blender_side_by_side.sh: Suzanne generation failed (see $log)" >&2; exit 1; }
    low="$out/suzanne/low.obj" high="$out/suzanne/high.obj"
fi
for f in "$low" "$high"; do [ -f "$f" ] || { echo "blender_side_by_side.sh: $f: no such file" >&2; exit 1; }; done

# maskbake NAME COUNT SEED [FLAGS]: one process, timed whole (wall seconds, peak RSS) into
# $out/NAME.time by /usr/bin/time, its outputs in $out/NAME.
run_maskbake() {
    local name=$1 count=$2 seed=$3
    shift 3
    /usr/bin/time -f "%e %M" -o "$out/$name.time" "$maskbake" bake --low "$low" --high "$high" --out "$out/$name" \
        --size "$size" --samples "$count" --ao-distance "$ao_distance" --ray-front "$extrusion" \
        --ray-back "$extrusion" --padding 0 --outputs ao "$@" --threads "$threads" --seed "$seed" --quiet \
        $maskbake_args >>"$log" 2>&1 ||
        { echo "blender_side_by_side.sh: maskbake failed (see $log)" >&2; return 1; }
}

# Blender NAME CONFIGS: one process imports once and bakes every configuration into $out/NAME
# (its blender.json times the import and each bake call), timed whole into $out/NAME.time.
run_blender() {
    /usr/bin/time -f "%e %M" -o "$out/$1.time" blender -b --factory-startup -noaudio -P bench/blender_bake_ao.py -- bake \
        --low "$low" --high "$high" --out "$out/$1" --size "$size" --threads "$threads" \
        --ao-distance "$ao_distance" --cage-extrusion "$extrusion" --configs "$2" >>"$log" 2>&1 ||
        { echo "blender_side_by_side.sh: the Blender bake failed (see $log)" >&2; return 1; }
}

if [ "$pairs" -gt 0 ]; then
    n=${samples%% *}
    echo "== $pairs pairs at $size x $size, $n samples: Blender (adaptive off), then maskbake"
    : >"$out/pairs.tsv"
    for ((i = 1; i <= pairs; ++i)); do
        run_blender "pair_blender" "off:$n" && run_maskbake "pair_maskbake" "$n" 1 || exit 1
        python3 - "$out" "$i" >>"$out/pairs.tsv" <<'PY' || exit 1
import json, os, sys
out, i = sys.argv[1], sys.argv[2]
b = json.load(open(os.path.join(out, "pair_blender", "blender.json")))
blender = b["seconds_start_and_import"] + b["bakes"][0]["seconds_bake"]
blender_wall = float(open(os.path.join(out, "pair_blender.time")).read().split()[0])
maskbake = float(open(os.path.join(out, "pair_maskbake.time")).read().split()[0])
print("%s\t%.1f\t%.1f\t%.2f\t%.2f\t%.2f" % (i, blender, blender_wall, maskbake, blender / maskbake, blender_wall / maskbake))
PY
        tail -n 1 "$out/pairs.tsv" | awk -F'\t' '{printf "   pair %s: Blender %s s (process %s s), maskbake %s s: %sx (processes %sx)\n", $1, $2, $3, $4, $5, $6}'
    done
    python3 - "$out/pairs.tsv" "$size" "$n" "$threads" >"$out/pairs.md" <<'PY' || exit 1
import statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
print("Blender with adaptive sampling off against maskbake, %sx%s, %s samples, %s threads, each pair run one "
      "right after the other. Blender s is its start-up and import plus the bake call as its script times them "
      "(the side-by-side report's figure); Blender process s and maskbake s are whole processes (/usr/bin/time), "
      "so the last column compares like with like.\n" % (sys.argv[2], sys.argv[2], sys.argv[3], sys.argv[4]))
print("| pair | Blender s | Blender process s | maskbake s | ratio | ratio of processes |")
print("|---:|---:|---:|---:|---:|---:|")
for r in rows:
    print("| %s | %s | %s | %s | %sx | %sx |" % tuple(r))
for col, what in ((4, "ratio"), (5, "ratio of processes")):
    ratios = sorted(float(r[col]) for r in rows)
    print("\nmedian %s %.2fx (range %.2fx to %.2fx)" % (what, statistics.median(ratios), ratios[0], ratios[-1]))
PY
    cat "$out/pairs.md"
    exit 0
fi

# maskbake: one process per run.
echo "== maskbake: $size x $size, samples $samples, converged $ref"
runs_json=""
for n in $samples ref; do
    # What Blender's bake makes, the AO map alone (ao.exr); the converged run also writes the
    # coverage and miss masks the comparison reads.
    if [ "$n" = ref ]; then count=$ref seed=2 name=maskbake_ref extra=--channels-exr; else count=$n seed=1 name=maskbake_$n extra=; fi
    run_maskbake "$name" "$count" "$seed" $extra || exit 1
    read -r wall rss_kb <"$out/$name.time"
    entry=$(python3 - "$out/$name/report.json" "$name" "$count" "$wall" "$rss_kb" "$n" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(json.dumps({"name": sys.argv[2], "samples": int(sys.argv[3]), "sampler": r["options"]["sampler"],
                  "seconds_process": float(sys.argv[4]), "seconds_bake": r["seconds"]["bake"],
                  "seconds_load": r["seconds"]["load"], "peak_rss_bytes": int(sys.argv[5]) * 1024,
                  "ref": sys.argv[6] == "ref"}))
PY
    ) || exit 1
    runs_json="$runs_json${runs_json:+,}$entry"
    echo "   $name: $wall s whole process"
done
echo "{\"ref_samples\": $ref, \"runs\": [$runs_json]}" >"$out/maskbake.json"

# Blender: one process imports once and bakes every configuration.
configs=""
for n in $samples; do configs="$configs${configs:+,}off:$n,default:$n"; done
configs="$configs,ref:$ref"
if [ -n "$reuse" ]; then
    echo "== blender: reusing $reuse/blender ($configs)"
    python3 - "$reuse/blender/blender.json" "$configs" "$size" <<'PY' ||
import json, sys
b = json.load(open(sys.argv[1]))
names = {x["name"] for x in b["bakes"]}
want = {c.replace(":", "_") for c in sys.argv[2].split(",")}
assert want <= names, "the earlier run lacks %s" % sorted(want - names)
import os
size = int(sys.argv[3])
for name in want:  # each bake is size x size floats
    f = os.path.join(os.path.dirname(sys.argv[1]), name + ".f32")
    assert os.path.getsize(f) == 4 * size * size, "%s is not a %d x %d bake" % (f, size, size)
PY
        { echo "blender_side_by_side.sh: $reuse/blender does not hold these Blender bakes" >&2; exit 1; }
    if [ "$(cd "$reuse" && pwd)" != "$(cd "$out" && pwd)" ]; then
        rm -rf "$out/blender" && cp -r "$reuse/blender" "$out/blender" && cp "$reuse/blender.time" "$out/blender.time" || exit 1
    fi
else
    echo "== blender: $configs"
    run_blender blender "$configs" || exit 1
    echo "   whole Blender process: $(cut -d' ' -f1 "$out/blender.time") s"
fi

blender -b --factory-startup -noaudio -P bench/blender_bake_ao.py -- compare --out "$out" --size "$size" --threads "$threads" --ao-distance "$ao_distance" \
    --cage-extrusion "$extrusion" --report "$out/side_by_side.md" >>"$log" 2>&1 ||
    { echo "blender_side_by_side.sh: the comparison failed (see $log)" >&2; exit 1; }
cat "$out/side_by_side.md"
echo "blender_side_by_side.sh: report in $out/side_by_side.md"
