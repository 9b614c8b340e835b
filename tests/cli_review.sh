#!/usr/bin/env bash
# cli_review.sh - regressions found in review: the tile scratch is sized by the image, not by
# --tile-size; seeds of 2^63 and more are reported as given; --seed is decimal (or 0x hex).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_review

mb_fixture well
B=(bake --low "$W/low.obj" --high "$W/high.ply" --quiet)

# A tiny image with the largest tile and supersample: the per-thread scratch must be 8x8x256
# samples, not 4096x4096x256 (68 GB, which malloc refuses). Same bytes as a small tile size.
expect 0 "$MASKBAKE" "${B[@]}" --size 8 --samples 4 --supersample 16 --tile-size 4096 --threads 1 --out "$T/big"
expect 0 "$MASKBAKE" "${B[@]}" --size 8 --samples 4 --supersample 16 --tile-size 3 --threads 2 --out "$T/small"
cmp "$T/big/mask.png" "$T/small/mask.png" || fail "mask.png depends on the tile size"

# Seeds: the report holds the seed given, over the whole 0..2^64-1 range.
seed_of() {
    python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["seed"])' "$1/report.json"
}
C=("${B[@]}" --size 4 --ao 0.5)
expect 0 "$MASKBAKE" "${C[@]}" --seed 18446744073709551615 --out "$T/s1"
[ "$(seed_of "$T/s1")" = 18446744073709551615 ] || fail "seed 2^64-1 reported as $(seed_of "$T/s1")"
expect 0 "$MASKBAKE" "${C[@]}" --seed 9223372036854775807 --out "$T/s2"
[ "$(seed_of "$T/s2")" = 9223372036854775807 ] || fail "seed 2^63-1 reported as $(seed_of "$T/s2")"
expect 0 "$MASKBAKE" "${C[@]}" --seed 010 --out "$T/s3"
[ "$(seed_of "$T/s3")" = 10 ] || fail "--seed 010 read as $(seed_of "$T/s3"), not 10"
expect 0 "$MASKBAKE" "${C[@]}" --seed 08 --out "$T/s4"
[ "$(seed_of "$T/s4")" = 8 ] || fail "--seed 08 read as $(seed_of "$T/s4")"
expect 0 "$MASKBAKE" "${C[@]}" --seed 0x10 --out "$T/s5"
[ "$(seed_of "$T/s5")" = 16 ] || fail "--seed 0x10 read as $(seed_of "$T/s5")"
for bad in " -1" " 5" "+5" "0x" "18446744073709551616"; do
    expect 2 "$MASKBAKE" "${C[@]}" --seed "$bad" --out "$T/bad"
done

# Nothing valid (the high poly is out of every projection ray's reach): every texel keeps AO 1
# whatever the padding; infinite padding must not fill an image without valid texels with 0.
printf 'v 1000 1000 1000\nv 1001 1000 1000\nv 1000 1000 1001\nf 1 3 2\n' >"$T/far.obj"
F=(bake --low "$W/low.obj" --high "$T/far.obj" --quiet --size 16 --samples 4 --no-dither --max-miss 1)
expect 0 "$MASKBAKE" "${F[@]}" --padding 4 --out "$T/far4"
expect 0 "$MASKBAKE" "${F[@]}" --padding inf --out "$T/farinf"
python3 - "$T/far4/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["covered_texels"] > 0 and r["miss_texels"] == r["covered_texels"], r
PY
cmp "$T/far4/mask.png" "$T/farinf/mask.png" || fail "--padding inf changes an image with no valid texel"
exit 0
