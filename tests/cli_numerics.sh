#!/usr/bin/env bash
# cli_numerics.sh - `maskbake bake` on the hard cases of issues 9 and 13: --out with missing
# parents, an inside-out high poly (--backface), cage checks, UVs outside [0, 1] (--uv-wrap),
# and what report.json and stderr say about each.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_numerics

mb_fixture well
LOW="$W/low.obj"
HIGH="$W/high.ply"
B=(bake --low "$LOW" --size 32 --samples 64 --ao-distance 0 --quiet --no-dither)

# report KEY... : prints report.json values of $T/$1 (first arg: the output directory).
report() {
    python3 - "$T/$1/report.json" "${@:2}" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
for k in sys.argv[2:]:
    v = r
    for part in k.split("."):
        v = v[part]
    print(v)
PY
}

# mean_g DIR : the mean of the mask map's G (AO) over the image, in [0, 1].
mean_g() {
    oiiotool --iconfig oiio:UnassociatedAlpha 1 "$T/$1/mask.png" --printstats 2>/dev/null |
        awk '/Stats Avg:/ { print $4 / 255; exit }'
}

# --out with missing parents: created like mkdir -p; a parent that is a file is named.
expect 0 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/new/a/b/c"
[ -s "$T/new/a/b/c/mask.png" ] || fail "--out a/b/c: no mask.png"
expect 0 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/new/a/b/c/"
touch "$T/file"
expect 4 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/file/x/y"
grep -q "file is not a directory" "$T/err" || fail "parent file not named: $(cat "$T/err")"
[ "$(wc -l < "$T/err")" -eq 1 ] || fail "error is not one line: $(cat "$T/err")"

# The right well: no back faces, no warning.
expect 0 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/right"
[ -z "$(grep -v ': note: ' "$T/err")" ] || fail "warning on the right well: $(cat "$T/err")"  # the metallic note may stand
[ "$(report right backface_hits)" -eq 0 ] || fail "back faces counted on the right well"
[ "$(report right options.backface)" = flip ] || fail "default --backface is not flip"

# Inside out: counted, warned about, and (flip, the default) baked like the right one.
"$MB_FIXTURES_BIN" well-inside-out "$T/inv" >/dev/null
expect 0 "$MASKBAKE" "${B[@]}" --high "$T/inv/high.ply" --out "$T/flip"
grep -q "looks inside out" "$T/err" || fail "no inside-out warning: $(cat "$T/err")"
hits=$(report flip projection_hits)
[ "$hits" -gt 0 ] && [ "$(report flip backface_hits)" -eq "$hits" ] || fail "back-face hits not counted"
python3 - "$(mean_g right)" "$(mean_g flip)" <<'PY'
import sys
a, b = map(float, sys.argv[1:])
# 1024 texels x 64 rays: the mean's noise is about 0.002; the two bakes share their rays.
assert abs(a - b) < 0.01, (a, b)
assert 0.3 < a < 0.6, a
PY
expect 0 "$MASKBAKE" "${B[@]}" --high "$T/inv/high.ply" --out "$T/keep" --backface keep
grep -q "baked as they are" "$T/err" || fail "keep not said: $(cat "$T/err")"
python3 -c "import sys; assert float(sys.argv[1]) > 0.95, sys.argv[1]" "$(mean_g keep)"
# auto: an open surface's shape cannot say which side is out, so it is kept, and the warning
# names --backface flip.
expect 0 "$MASKBAKE" "${B[@]}" --high "$T/inv/high.ply" --out "$T/auto" --backface auto
grep -q "may be inside out (bake with --backface flip)" "$T/err" || fail "auto: no inside-out warning: $(cat "$T/err")"
[ "$(report auto inside_out_triangles)" -eq 0 ] || fail "auto: an open surface called inside out"
[ "$(report auto options.backface)" = auto ] || fail "auto not reported"
python3 -c "import sys; assert float(sys.argv[1]) > 0.95, sys.argv[1]" "$(mean_g auto)"
expect 0 "$MASKBAKE" "${B[@]}" --high "$T/inv/high.ply" --out "$T/ignore" --backface=ignore --max-miss 1
[ "$(report ignore miss_texels)" -eq "$(report ignore covered_texels)" ] || fail "ignore: not every texel missed"
[ "$(report ignore options.backface)" = ignore ] || fail "ignore not reported"
expect 2 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/bad" --backface sideways
grep -q "flip, ignore, keep or auto" "$T/err" || fail "bad --backface not explained"

# --projection: reported; on the well (one surface under every texel) both rules bake the same
# bits; an unknown rule is a usage error naming the choices.
[ "$(report right options.projection)" = cage-first ] || fail "default --projection is not cage-first"
expect 0 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/nearest" --projection nearest
[ "$(report nearest options.projection)" = nearest ] || fail "nearest not reported"
cmp -s "$T/right/mask.png" "$T/nearest/mask.png" || fail "nearest changed the well's bake"
expect 2 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/bad" --projection farthest
grep -q "cage-first or nearest" "$T/err" || fail "bad --projection not explained: $(cat "$T/err")"

# --bvh: reported; low bakes the well like the default (its AO rays' answers do not depend on
# the BVH; a projection tie at a shared edge could move a hit by rounding only).
[ "$(report right options.bvh)" = medium ] || fail "default --bvh is not medium"
expect 0 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/bvhlow" --bvh low
[ "$(report bvhlow options.bvh)" = low ] || fail "--bvh low not reported"
expect 0 "$MASKBAKE" compare "$T/bvhlow/mask.png" "$T/right/mask.png" --max-abs 0.02
expect 2 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/bad" --bvh fastest
grep -q "medium, low or high" "$T/err" || fail "bad --bvh not explained: $(cat "$T/err")"

# Cages: renumbered vertices are the same cage (the projection reads the cage through its own
# faces); triangles in another order are exit 3 naming the cage and the triangle; a cage
# identical to the low poly bakes, with a warning that it does not enclose it.
python3 - "$LOW" "$T/renumbered.obj" "$T/reordered.obj" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
vs = [l for l in lines if l.startswith("v ")]
n = len(vs)
out = [l for l in lines if not l.startswith("v ") and not l.startswith("f ")]
out += vs[1:] + vs[:1]                  # vertex i (1-based) moves to position i - 1, 1 to n
faces = []
for l in lines:
    if l.startswith("f "):
        corners = []
        for c in l.split()[1:]:
            parts = c.split("/")
            i = int(parts[0])
            parts[0] = str(n if i == 1 else i - 1)
            corners.append("/".join(parts))
        faces.append("f " + " ".join(corners))
open(sys.argv[2], "w").write("\n".join(out + faces) + "\n")
faces[0], faces[1] = faces[1], faces[0]
open(sys.argv[3], "w").write("\n".join(out + faces) + "\n")
PY
expect 0 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/cage0" --cage "$T/renumbered.obj"
expect 3 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/cage1" --cage "$T/reordered.obj"
grep -q "reordered.obj (cage): triangle [0-9]* .*does not connect like the low poly" "$T/err" || fail "reordered cage not explained: $(cat "$T/err")"
[ ! -e "$T/cage1/mask.png" ] || fail "output written despite the cage error"
expect 0 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/cage2" --cage "$LOW"
grep -q "cage vertices lie on or under the low poly" "$T/err" || fail "no enclosure warning: $(cat "$T/err")"
[ "$(report cage2 cage_vertices_not_enclosing)" -eq 81 ] || fail "not-enclosing count"

# UVs in v 1.0005..1.9987: repeat (default) covers the atlas; clip covers nothing, warns and
# fails (exit 1: a bake that covers no texel writes nothing), naming the UVs' bounds.
"$MB_FIXTURES_BIN" helmet-uvs "$T/helmet" >/dev/null
expect 0 "$MASKBAKE" "${B[@]}" --low "$T/helmet/low.obj" --high "$T/helmet/high.ply" --out "$T/rep"
[ "$(report rep covered_texels)" -ge 960 ] || fail "repeat covered $(report rep covered_texels) of 1024"
[ "$(report rep uv_clipped_triangles)" -eq 0 ] || fail "repeat clipped triangles"
[ "$(report rep options.uv_wrap)" = repeat ] || fail "default --uv-wrap is not repeat"
[ -z "$(grep -v ': note: ' "$T/err")" ] || fail "warning with repeat: $(cat "$T/err")"
expect 1 "$MASKBAKE" "${B[@]}" --low "$T/helmet/low.obj" --high "$T/helmet/high.ply" --out "$T/clip" --uv-wrap clip
[ ! -e "$T/clip" ] || fail "clip covered no texel, yet wrote $(ls "$T/clip")"
grep -q "low.obj: 0 of the 1024 texels covered: its UVs (set 0) span \[0.0005 1.0005\]" "$T/err" ||
    fail "no failure naming the UV bounds: $(cat "$T/err")"
grep -q "128 of 128 triangles reach outside the UV square" "$T/err" || fail "no clip warning: $(cat "$T/err")"
expect 2 "$MASKBAKE" "${B[@]}" --high "$HIGH" --out "$T/bad" --uv-wrap mirror

# The box with a chart in each of six UV tiles: repeat bakes all six, clip one (two overlap).
"$MB_FIXTURES_BIN" tiled-box "$T/box" >/dev/null
expect 0 "$MASKBAKE" bake --low "$T/box/low.obj" --high "$T/box/high.ply" --size 96 --samples 8 --quiet \
    --out "$T/box-rep"
expect 0 "$MASKBAKE" bake --low "$T/box/low.obj" --high "$T/box/high.ply" --size 96 --samples 8 --quiet \
    --out "$T/box-clip" --uv-wrap clip
python3 - "$(report box-rep covered_texels)" "$(report box-clip covered_texels)" <<'PY'
import sys
rep, clip = map(int, sys.argv[1:])
assert clip > 0 and rep > 4.5 * clip, (rep, clip)  # five distinct cells against one
PY
echo "cli_numerics: ok"
