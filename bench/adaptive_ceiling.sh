#!/usr/bin/env bash
# How far adaptive sampling can go on a mesh: bakes the AO map with uniform sobol at several
# counts under several seeds, with --ao-error at several targets, and a converged reference,
# then reports (Blender's Python reads the EXRs) the rays adaptive sampling needs for each
# uniform count's RMSE, and the rays an oracle needs that knows every texel's error scale
# (each texel's MSE as c n^-alpha, c fitted from all counts of all seeds but the last, the
# count per texel chosen to minimise MSE + lambda n, scored on the last seed). When even the
# oracle saves little, the texels' errors are alike and no per-texel rule can do better.
#
# usage: bash bench/adaptive_ceiling.sh [--low LOW --high HIGH] [--size N] [--seeds "1 2 3 4"]
#            [--counts "16 32 64 128 256 512 1024"] [--targets "0.05 0.03 0.02 0.014 0.01 0.007 0.005"]
#            [--ref N] [--ao-distance D] [--cage-extrusion E] [--threads N] [--out DIR] [--no-build]
#   default   the demo sculpt (fixtures/demo), 512 x 512, the counts, seeds and targets above,
#             the reference at 4096 samples (seed 9), maskbake's default AO distance and search
#             distances; report in bench-results/adaptive_ceiling/ceiling.md. Suzanne (made by
#             bench/blender_side_by_side.sh --suzanne 6) with --ao-distance 0.5 --cage-extrusion
#             0.05 took about 4 minutes on 2 cores.
# Exit: 0 done, 1 a step failed, 2 usage, 77 skipped (blender is not installed).
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1

usage() { echo "usage: bash bench/adaptive_ceiling.sh [--low L --high H] [--size N] [--seeds LIST] [--counts LIST] [--targets LIST] [--ref N] [--ao-distance D] [--cage-extrusion E] [--threads N] [--out DIR] [--no-build]" >&2; exit 2; }

low=fixtures/demo/low.obj high=fixtures/demo/high.ply size=512 seeds="1 2 3 4" counts="16 32 64 128 256 512 1024"
targets="0.05 0.03 0.02 0.014 0.01 0.007 0.005" ref=4096 ao_distance="" extrusion="" threads=2
out=bench-results/adaptive_ceiling build=1
while [ $# -gt 0 ]; do
    case "$1" in
        --no-build) build=0; shift ;;
        --low|--high|--size|--seeds|--counts|--targets|--ref|--ao-distance|--cage-extrusion|--threads|--out)
            [ $# -ge 2 ] || usage
            case "$1" in
                --low) low=$2 ;; --high) high=$2 ;; --size) size=$2 ;; --seeds) seeds=$2 ;; --counts) counts=$2 ;;
                --targets) targets=$2 ;; --ref) ref=$2 ;; --ao-distance) ao_distance=$2 ;;
                --cage-extrusion) extrusion=$2 ;; --threads) threads=$2 ;; --out) out=$2 ;;
            esac
            shift 2 ;;
        *) usage ;;
    esac
done
[ "$(echo $seeds | wc -w)" -ge 2 ] || { echo "adaptive_ceiling.sh: --seeds needs two or more (the oracle learns from all but the last)" >&2; exit 2; }

. bench/blender_lib.sh
bench_need_blender adaptive_ceiling.sh "it reads the EXRs"
bench_setup adaptive_ceiling.sh "$out" ceiling.log "$build"
for f in "$low" "$high"; do [ -f "$f" ] || { echo "adaptive_ceiling.sh: $f: no such file" >&2; exit 1; }; done

flags=(--low "$low" --high "$high" --size "$size" --padding 0 --outputs ao --threads "$threads" --quiet)
[ -n "$ao_distance" ] && flags+=(--ao-distance "$ao_distance")
[ -n "$extrusion" ] && flags+=(--ray-front "$extrusion" --ray-back "$extrusion")
bake() { # NAME FLAGS...
    local name=$1
    shift
    "$maskbake" bake "${flags[@]}" --out "$out/$name" "$@" >>"$log" 2>&1 ||
        { echo "adaptive_ceiling.sh: maskbake failed for $name (see $log)" >&2; exit 1; }
}
largest=1
for n in $counts; do [ "$n" -gt "$largest" ] && largest=$n; done
echo "== reference ($ref samples), uniform ($counts) x seeds ($seeds), adaptive ($targets)"
bake ref --samples "$ref" --seed 9 --channels-exr
for s in $seeds; do for n in $counts; do bake "u${n}_s$s" --samples "$n" --seed "$s"; done; done
first_seed=${seeds%% *}
for t in $targets; do bake "a$t" --ao-error "$t" --samples-max "$((4 * largest))" --seed "$first_seed"; done

python3 - "$out/ceiling.json" "$counts" "$seeds" "$targets" "$ref" <<'PY' || exit 1
import json, sys
json.dump({"ref": "ref", "ref_samples": int(sys.argv[5]), "counts": [int(x) for x in sys.argv[2].split()],
           "seeds": [int(x) for x in sys.argv[3].split()], "targets": sys.argv[4].split()}, open(sys.argv[1], "w"))
PY
blender -b --factory-startup -noaudio -P bench/blender_bake_ao.py -- ceiling --out "$out" --size "$size" \
    --report "$out/ceiling.md" >>"$log" 2>&1 || { echo "adaptive_ceiling.sh: the analysis failed (see $log)" >&2; exit 1; }
cat "$out/ceiling.md"
echo "adaptive_ceiling.sh: report in $out/ceiling.md"
