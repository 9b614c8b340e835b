#!/usr/bin/env bash
# cli_golden.sh - regression bakes: each fixture of fixtures/golden/ is baked again and compared
# with its golden (`maskbake compare` in folder mode) within tolerances derived from measured
# noise, not bits, so changes that redraw the AO noise (samplers, ray offsets) pass while a
# systematic change fails.
#
# The tolerances live in fixtures/golden/golden.json, written by scripts/update-golden.sh from
# 8 bakes with other seeds compared with the seed-0 golden, at 128 x 128, 256 samples,
# --no-dither: max_rmse = mean + 6 sd of the seed-to-seed RMSE (floor 1/255), max_bias =
# |mean| + 6 sd of the bias (floor 0.5/255). Measured when the goldens were made (2 cores):
#   well       RMSE 0.04191 +- 0.00019, bias -0.00017 +- 0.00027 -> --max-rmse 0.04305 --max-bias 0.00196
#   demo       RMSE 0.00641 +- 0.00023, bias +0.00023 +- 0.00010 -> --max-rmse 0.00779 --max-bias 0.00196
#   seam-cube  RMSE 0 (AO is exactly 1: no noise)              -> --max-rmse 0.00392 --max-bias 0.00196
# (0.042 is sqrt(2) times the per-bake noise sqrt(A (1 - A) / 256) of the well's floor.)
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_golden
GOLDEN="$MB_SOURCE_DIR/fixtures/golden"

# One line per fixture: name, mesh source, max_rmse, max_bias; then the bake arguments.
python3 - "$GOLDEN/golden.json" >"$T/plan" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
for name, f in g["fixtures"].items():
    print(name, f["meshes"], repr(f["max_rmse"]), repr(f["max_bias"]))
print("bake", *g["bake"])
PY
read -r -a BAKE_ARGS < <(grep '^bake ' "$T/plan" | cut -d' ' -f2-)
[ "$(grep -vc '^bake ' "$T/plan")" -ge 3 ] || fail "golden.json lists fewer than 3 fixtures: $(cat "$T/plan")"

# mesh_dir NAME SOURCE : sets M to the folder holding NAME's low.obj and high.ply.
mesh_dir() {
    if [ "$2" = generate ]; then
        M="$T/mesh-$1"
        [ -d "$M" ] || "$MB_FIXTURES_BIN" "$1" "$M" >/dev/null
    else
        M="$MB_SOURCE_DIR/$2"
    fi
}

# Every golden, baked again, within its tolerances (the difference images stay in $T on failure).
mapfile -t PLAN < <(grep -v '^bake ' "$T/plan")
for line in "${PLAN[@]}"; do
    read -r name source max_rmse max_bias <<<"$line"
    mesh_dir "$name" "$source"
    expect 0 "$MASKBAKE" bake --low "$M/low.obj" --high "$M/high.ply" "${BAKE_ARGS[@]}" --quiet --out "$T/$name"
    expect 0 "$MASKBAKE" compare "$GOLDEN/$name" "$T/$name" --max-rmse "$max_rmse" --max-bias "$max_bias" \
        --diff "$T/$name-diff"
    grep -q "2 pairs: 2 within the limits" "$T/out" || fail "$name: not both images compared: $(cat "$T/out")"
done

# The tolerances let a new draw of the noise through: a seed that none of the measurements used.
read -r _ source max_rmse max_bias < <(grep '^well ' "$T/plan")
mesh_dir well "$source"
NEW_SEED=()
for a in "${BAKE_ARGS[@]}"; do
    if [ "${prev:-}" = --seed ]; then a=9; fi
    NEW_SEED+=("$a")
    prev=$a
done
expect 0 "$MASKBAKE" bake --low "$M/low.obj" --high "$M/high.ply" "${NEW_SEED[@]}" --quiet --out "$T/well-seed9"
expect 0 "$MASKBAKE" compare "$GOLDEN/well" "$T/well-seed9" --max-rmse "$max_rmse" --max-bias "$max_bias"

# ... but not a systematic change: an AO distance 3% short of the default (1.136) brightens the
# floor by about 0.016 on average. Same seed, so the RMSE stays under its limit (about 0.02);
# the bias limit is what catches it.
expect 0 "$MASKBAKE" bake --low "$M/low.obj" --high "$M/high.ply" "${BAKE_ARGS[@]}" --ao-distance 1.1 \
    --quiet --out "$T/well-short"
expect 1 "$MASKBAKE" compare "$GOLDEN/well" "$T/well-short" --max-rmse "$max_rmse" --max-bias "$max_bias"
grep -q "over .*--max-bias" "$T/out" || fail "a systematic shift was not caught by the bias: $(cat "$T/out")"
echo "cli_golden: ok"
