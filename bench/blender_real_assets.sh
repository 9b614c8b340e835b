#!/usr/bin/env bash
# blender_real_assets.sh - Blender 3.4's cage bake against maskbake's defaults on the real-asset
# suite's models (tests/cli_real_assets.sh: the sculpt, hard-surface and helmet stand-ins of
# tests/real_asset_standins.py, and assimp's Wuson in fixtures/real_assets), each through
# bench/blender_side_by_side.sh with the AO distance and cage extrusion maskbake's defaults
# pick for it (10% of the high poly's diagonal; --ray-front, 5% of the low poly's). Prints one
# line a model: over the interior texels both tools cover, RMSE between the converged bakes,
# the share more than 0.1 apart and the RMSE without those; and the same for maskbake's
# `--backface auto` (Blender's own back-face rule) against the same Blender bake.
#
#   bash bench/blender_real_assets.sh [--out DIR] [--size N] [--samples N] [--ref N] [--no-build] [--check]
#   defaults: bench-results/blender-real-assets, 256 x 256, 16 samples, converged bakes at 256
#   --check   exit 1 unless the defaults agree with Blender where no rule differs by design: on
#             the sculpt and the helmet at most 0.5% of texels apart and RMSE 0.01 without them;
#             on the hard-surface kit at most 1% apart and RMSE 0.02 without them (its
#             16-sample noise is larger);
#             on Wuson (51 open parts of mixed winding, whose backs Blender bakes as they are)
#             under --backface auto at most 10% apart (ctest -L blender runs it so)
#
# Bounded: each Blender run under `timeout` (MB_BLENDER_TIMEOUT seconds, default 900); at the
# defaults about 1-2 minutes a model on 2 cores. Exit: 0 done, 1 a step failed or timed out,
# 2 usage, 77 skipped (blender is not installed).
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
usage() { echo "usage: bash bench/blender_real_assets.sh [--out DIR] [--size N] [--samples N] [--ref N] [--no-build] [--check]" >&2; exit 2; }
out=bench-results/blender-real-assets size=256 samples=16 ref=256 build=1 check=0
while [ $# -gt 0 ]; do
    case "$1" in
        --no-build) build=0; shift ;;
        --check) check=1; shift ;;
        --out|--size|--samples|--ref)
            [ $# -ge 2 ] || usage
            case "$1" in --out) out=$2 ;; --size) size=$2 ;; --samples) samples=$2 ;; --ref) ref=$2 ;; esac
            shift 2 ;;
        *) usage ;;
    esac
done
. bench/blender_lib.sh
bench_need_blender blender_real_assets.sh "it bakes with Blender"
bench_setup blender_real_assets.sh "$out" real_assets.log "$build"
models=$out/models
python3 tests/real_asset_standins.py "$models" || exit 1
# Blender's importer reads the low poly as OBJ; the high poly stays the suite's PLY.
"${MB_BUILD_DIR:-build}/bench/decimate" fixtures/real_assets/wuson_low.ply "$models/wuson_low.obj" >>"$log" 2>&1 &&
    cp fixtures/real_assets/wuson_high.ply "$models/" || { echo "blender_real_assets.sh: the Wuson low poly (see $log)" >&2; exit 1; }

summary() { # SIDE_BY_SIDE.md: "RMSE r, p% apart, RMSE w without" from its converged comparison
    sed -n 's/.*RMSE \([0-9.]*\), mean difference.*, \([0-9.]*\)% of texels differ by more than 0.1.*without those, RMSE \([0-9.]*\)\..*/RMSE \1, \2% apart, \3 without/p' "$1"
}
printf '%-12s %-44s %s\n' model "default (cage-first, --backface flip)" "--backface auto"
for name in sculpt hardsurface helmet wuson; do
    low=$models/${name}_low.obj high=$models/${name}_high.obj
    [ "$name" != wuson ] || high=$models/wuson_high.ply
    # The distances maskbake's defaults pick, read from a small bake's report.
    "$maskbake" bake --low "$low" --high "$high" --out "$out/$name-defaults" --size 16 --samples 1 --outputs ao --force --quiet >>"$log" 2>&1 ||
        { echo "blender_real_assets.sh: $name: maskbake failed (see $log)" >&2; exit 1; }
    read -r ao_distance extrusion < <(python3 -c 'import json, sys; o = json.load(open(sys.argv[1]))["options"]
print(o["ao_distance"], o["ray_front"])' "$out/$name-defaults/report.json")
    common=(--low "$low" --high "$high" --size "$size" --samples "$samples" --ref "$ref" --ao-distance "$ao_distance"
            --cage-extrusion "$extrusion" --no-build)
    MB_BUILD_DIR=${MB_BUILD_DIR:-build} timeout "${MB_BLENDER_TIMEOUT:-900}" bash bench/blender_side_by_side.sh "${common[@]}" \
        --out "$out/$name" >>"$log" 2>&1 || { echo "blender_real_assets.sh: $name: the side-by-side run failed (see $log)" >&2; exit 1; }
    MB_BUILD_DIR=${MB_BUILD_DIR:-build} bash bench/blender_side_by_side.sh "${common[@]}" --out "$out/$name-auto" \
        --reuse-blender "$out/$name" --maskbake-args "--backface auto" >>"$log" 2>&1 ||
        { echo "blender_real_assets.sh: $name: the --backface auto run failed (see $log)" >&2; exit 1; }
    printf '%-12s %-44s %s\n' "$name" "$(summary "$out/$name/side_by_side.md")" "$(summary "$out/$name-auto/side_by_side.md")"
    if [ "$check" = 1 ]; then
        case $name in
            sculpt|helmet) report=$out/$name/side_by_side.md apart=0.5 without=0.01 ;;
            hardsurface) report=$out/$name/side_by_side.md apart=1 without=0.02 ;;
            wuson) report=$out/$name-auto/side_by_side.md apart=10 without=1 ;;
        esac
        read -r _ _ p _ w _ < <(summary "$report" | tr -d ',%')
        python3 -c 'import sys; sys.exit(0 if float(sys.argv[1]) <= float(sys.argv[2]) and float(sys.argv[3]) <= float(sys.argv[4]) else 1)' \
            "$p" "$apart" "$w" "$without" || { echo "blender_real_assets.sh: $name: $p% apart (limit $apart%), RMSE $w without (limit $without)" >&2; failed=1; }
    fi
done
echo "blender_real_assets.sh: reports in $out/*/side_by_side.md"
exit "${failed:-0}"
