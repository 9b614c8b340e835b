#!/usr/bin/env bash
# real_assets.sh - bakes layered public sample models with each projection rule and prints, per
# model and rule, the share of covered texels whose AO is exactly 0, the mean AO, the share
# missed, the share of projection hits that are not the outside-in first hit, and for a
# reversed-winding copy the agreement with the right winding's bake.
#
#   bash bench/real_assets.sh ASSETS OUT [SIZE] [SAMPLES]
#
# ASSETS holds the sample files (not committed; their sources and licences are in
# docs/testing.md): DamagedHelmet.glb (Khronos sample, CC BY 4.0), ogre.obj
# (common-3d-test-models), Wuson.off (assimp's test models, BSD). Low polys are made here by
# bench/decimate (meshoptimizer; a grid atlas), so the runs need nothing but those files.
set -euo pipefail
assets=${1:?ASSETS folder}
out=${2:?OUT folder}
size=${3:-256}
samples=${4:-64}
build=${MB_BUILD_DIR:-build}
maskbake=$build/maskbake
decimate=$build/bench/decimate
stats=$build/bench/ao_stats
rules=${MB_RULES:-"nearest cage-first"}
mkdir -p "$out"

low_of() { # NAME SOURCE TRIANGLES: the low poly $out/NAME_low.obj
    [ -f "$out/$1_low.obj" ] || "$decimate" "$2" "$out/$1_low.obj" --triangles "$3" --uv grid 2>>"$out/log"
}
bake() { # DIR LOW HIGH RULE [ARGS...]
    local dir=$1 low=$2 high=$3 rule=$4
    shift 4
    "$maskbake" bake --low "$low" --high "$high" --out "$dir" --size "$size" --samples "$samples" --seed 1 \
        --threads 2 --outputs ao --channels-exr --max-miss 1 --force --projection "$rule" "$@" >>"$out/log" 2>&1
}

disagreements() { # DIR: the share of projection hits that are not the outside-in first hit
    python3 -c 'import json, sys; r = json.load(open(sys.argv[1] + "/report.json"))
print("%.1f%% of hits not the outside-in first" % (100.0 * r["outside_in_disagreements"] / max(1, r["projection_hits"])))' "$1"
}

printf '%-34s %-11s %s\n' model rule figures
for model in helmet ogre wuson; do
    case $model in
        helmet) src=$assets/DamagedHelmet.glb tris=3000 ;;
        ogre) src=$assets/ogre.obj tris=3000 ;;
        wuson) src=$assets/Wuson.off tris=1500 ;;
    esac
    [ -f "$src" ] || { echo "$model: $src missing, skipped"; continue; }
    low_of "$model" "$src" "$tris"
    for rule in $rules; do
        bake "$out/$model-$rule" "$out/${model}_low.obj" "$src" "$rule"
        printf '%-34s %-11s %s, %s\n' "$model ($tris-triangle low)" "$rule" "$("$stats" "$out/$model-$rule")" \
            "$(disagreements "$out/$model-$rule")"
    done
    if [ "$model" = wuson ]; then # the same high poly inside out, against the right one's bake
        "$decimate" "$src" "$out/wuson_reversed.ply" --reverse 2>>"$out/log"
        for rule in $rules; do
            bake "$out/wuson-reversed-$rule" "$out/wuson_low.obj" "$out/wuson_reversed.ply" "$rule"
            printf '%-34s %-11s %s\n' "wuson reversed vs right" "$rule" \
                "$("$stats" "$out/wuson-reversed-$rule" "$out/wuson-$rule")"
        done
    fi
done
