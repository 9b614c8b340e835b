#!/usr/bin/env bash
# cli_preview.sh - `maskbake preview DIR` end to end: bakes with --channels-exr, draws the sheet,
# and reads preview.png back: its size from the documented geometry, the mask map's G tile
# against ao.exr downsampled, constant channels, a plane whose right half misses (magenta),
# uncovered texels (black), the UV wireframe (and where the low poly is found), a heat map, a
# compare difference image, and the refusals (no report, bad tile, over an input or a user file).
set -euo pipefail
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_preview
cd "$T"
M="$MASKBAKE"

PROBE="${MB_PREVIEW_PROBE:?}"

# tiles JSON : writes JSON.tiles, one "LABEL|x y width height" line per picture of a --json layout.
tiles() {
    python3 - "$1" > "$1.tiles" <<'PY'
import json, sys
for t in json.load(open(sys.argv[1]))["tiles"]:
    print("%s|%d %d %d %d" % (t["label"], t["x"], t["y"], t["width"], t["height"]))
PY
}

# tile JSON LABEL : "x y width height" of the picture labelled LABEL (empty when there is none).
tile() {
    grep -F "$2|" "$1.tiles" | head -1 | cut -d'|' -f2
}

# within "min r g b max r g b" LO HI [CHANNELS] : every listed channel (default 0 1 2) of a
# preview_probe stats line has its min and max in [LO, HI].
within() {
    awk -v lo="$2" -v hi="$3" -v chans="${4:-0 1 2}" \
        '{ n = split(chans, c, " "); for (i = 1; i <= n; ++i) if ($(2 + c[i]) < lo || $(6 + c[i]) > hi) exit 1 }' <<<"$1"
}

# line N TEXT : the Nth line of TEXT.
line() {
    sed -n "${1}p" <<<"$2"
}

# ---------------------------------------------------------------- the demo sculpt at 256^2
D="$MB_SOURCE_DIR/fixtures/demo"
expect 0 "$M" bake --low "$D/low.obj" --high "$D/high.ply" --out demo --size 256 --samples 16 \
    --channels-exr --metallic 0.2 --detail-mask 0.4 --smoothness 0.8 --no-dither --quiet
expect 0 "$M" preview demo --tile 128 --json
cp "$T/out" demo.json
tiles demo.json
[ -f demo/preview.png ] || fail "no demo/preview.png"
# 4 columns of 128; a title band (26), then 4 rows (mask; orm; normal; coverage + ao.exr),
# each a two-line label band (12 + 6 + 10 + 4 = 32) over 128: 8 + 26 + 4 * 160 + 3 * 8 + 8.
oiiotool --info demo/preview.png | grep -q "552 x  *706, 3 channel, uint8 png" ||
    fail "sheet size: $(oiiotool --info demo/preview.png)"
python3 - demo.json <<'PY' || fail "labels or notes: $(cat demo.json)"
import json, sys
d = json.load(open(sys.argv[1]))
got = [(t["label"], t["note"]) for t in d["tiles"]]
want = [("mask.png R metallic", "constant 0.2"), ("mask.png G ao", ""),
        ("mask.png B detail_mask", "constant 0.4"), ("mask.png A smoothness", "constant 0.8"),
        ("orm.png R ao", ""), ("orm.png G roughness", "constant 0.2"),
        ("orm.png B metallic", "constant 0.2"), ("normal.png R normal.x", ""),
        ("normal.png G normal.y", ""), ("normal.png B normal.z", ""), ("normal.png RGB", ""),
        ("coverage, misses, UVs", "magenta: miss  cyan: UVs"), ("ao.exr", "")]
assert (d["width"], d["height"], d["tile"]) == (552, 706, 128), d
assert got == want, got
PY

# The G tile is AO downsampled 2:1 with lanczos3 (read with unassociated alpha: A = 0.8 would
# scale it by 0.8 otherwise), within the two 8-bit roundings.
oiiotool demo/ao.exr --resize:filter=lanczos3 128x128 --clamp:min=0:max=1 -o ao_ref.exr
for label in "mask.png G ao" "orm.png R ao" "ao.exr"; do
    # shellcheck disable=SC2046
    worst=$("$PROBE" diff demo/preview.png $(tile demo.json "$label") ao_ref.exr)
    awk -v w="$worst" 'BEGIN { exit !(w <= 0.006) }' || fail "$label differs from ao.exr downsampled by $worst"
done
# The normal map's colour tile is normal.png downsampled the same way.
oiiotool demo/normal.png --resize:filter=lanczos3 128x128 --clamp:min=0:max=1 -o normal_ref.exr
# shellcheck disable=SC2046
worst=$("$PROBE" diff demo/preview.png $(tile demo.json "normal.png RGB") normal_ref.exr)
awk -v w="$worst" 'BEGIN { exit !(w <= 0.006) }' || fail "the RGB tile differs from normal.png downsampled by $worst"
# shellcheck disable=SC2046
st=$("$PROBE" stats demo/preview.png $(tile demo.json "mask.png R metallic") $(tile demo.json "mask.png B detail_mask") \
    $(tile demo.json "mask.png A smoothness") $(tile demo.json "orm.png G roughness"))
within "$(line 1 "$st")" 0.199 0.201 || fail "metallic tile is not 0.2: $(line 1 "$st")"
within "$(line 2 "$st")" 0.399 0.401 || fail "detail-mask tile is not 0.4: $(line 2 "$st")"
within "$(line 3 "$st")" 0.799 0.801 || fail "smoothness tile is not 0.8: $(line 3 "$st")"
within "$(line 4 "$st")" 0.199 0.201 || fail "roughness tile is not 1 - 0.8: $(line 4 "$st")"

# Same inputs, same bits; a second run replaces its own sheet without --force.
cp demo/preview.png first.png
expect 0 "$M" preview demo --tile 128
cmp -s first.png demo/preview.png || fail "a second run drew a different sheet"

# A difference image of `maskbake compare` (4 panels of 256 x 256) spans the 4 columns.
oiiotool --iconfig oiio:UnassociatedAlpha 1 demo/mask.png --fill:color=1,0,0.5,0 64x32+20+100 \
    -d uint8 -o touched.png
expect 1 "$M" compare demo/mask.png touched.png --diff diff.png
expect 0 "$M" preview demo --tile 128 --diff diff.png --out with_diff.png --json
cp "$T/out" diff.json
tiles diff.json
rect=$(tile diff.json "diff diff.png")
[ "$(cut -d' ' -f3,4 <<<"$rect")" = "512 128" ] || fail "diff tile: $rect"
oiiotool diff.png --resize:filter=lanczos3 512x128 --clamp:min=0:max=1 -o diff_ref.exr
# shellcheck disable=SC2086
worst=$("$PROBE" diff with_diff.png $rect diff_ref.exr)
awk -v w="$worst" 'BEGIN { exit !(w <= 0.006) }' || fail "the diff tile differs from diff.png downsampled by $worst"

# ---------------------------------------------------------------- misses: half a plane
# low: the square [-1, 1]^2 at y = 0 with u = 0.75 (x + 1) / 2; high: only its x < 0 half. At
# 64^2 (tile 64: no resampling) columns 0..23 hit, 24..47 miss, 48..63 are not covered.
mkdir -p half
cat > half/low.obj <<'EOF'
v -1 0 -1
v 1 0 -1
v 1 0 1
v -1 0 1
vt 0 0
vt 0.75 0
vt 0.75 1
vt 0 1
f 1/1 4/4 3/3
f 1/1 3/3 2/2
EOF
cat > half/high.obj <<'EOF'
v -1 0 -1
v 0 0 -1
v 0 0 1
v -1 0 1
f 1 4 3
f 1 3 2
EOF
expect 0 "$M" bake --low half/low.obj --high half/high.obj --out halfout --size 64 --samples 4 \
    --channels-exr --quiet
grep -q '"miss_texels": 1536,' halfout/report.json || fail "half plane: $(grep miss_texels halfout/report.json)"
expect 0 "$M" preview halfout --tile 64 --json
cp "$T/out" half.json
tiles half.json
read -r cx cy cw ch <<<"$(tile half.json "coverage, misses, UVs")"
[ "$cw $ch" = "64 64" ] || fail "coverage tile $cw x $ch"
# Misses (columns 26..45), hits (2..22, away from the diagonal edge), uncovered (50..63), and
# the UV edge u = 0 (column 0): cyan over the grey, so R darker and G, B brighter than 0.5.
st=$("$PROBE" stats halfout/preview.png $((cx + 26)) $((cy + 2)) 20 60  $((cx + 2)) $((cy + 2)) 21 19 \
    $((cx + 50)) $((cy + 2)) 14 59  "$cx" $((cy + 2)) 1 58)
within "$(line 1 "$st")" 1 1 "0 2" && within "$(line 1 "$st")" 0 0 1 || fail "misses are not magenta: $(line 1 "$st")"
within "$(line 2 "$st")" 0.5 0.502 || fail "hits are not grey: $(line 2 "$st")"
within "$(line 3 "$st")" 0 0 || fail "uncovered is not black: $(line 3 "$st")"
within "$(line 4 "$st")" 0 0.3 0 && within "$(line 4 "$st")" 0.6 1 "1 2" || fail "no cyan UV edge at u = 0: $(line 4 "$st")"

# Where the low poly comes from: report.json's inputs.low, else DIR/model.gltf, else none.
mv half/low.obj half/low_moved.obj
expect 0 "$M" preview halfout --tile 64 --out from_gltf.png
within "$("$PROBE" stats from_gltf.png "$cx" $((cy + 2)) 1 58)" 0 0.3 0 || fail "no UV edge from model.gltf"
mv halfout/model.gltf halfout/model.gltf.away
expect 0 "$M" preview halfout --tile 64 --out no_wire.png --json
grep -q "no low poly found" "$T/err" || fail "no warning without a low poly: $(cat "$T/err")"
grep -q '"label": "coverage, misses"' "$T/out" || fail "label without a wireframe: $(cat "$T/out")"
within "$("$PROBE" stats no_wire.png "$cx" $((cy + 2)) 1 58)" 0.5 0.502 || fail "a wireframe without a low poly"
expect 0 "$M" preview halfout --tile 64 --out with_low.png --low half/low_moved.obj
within "$("$PROBE" stats with_low.png "$cx" $((cy + 2)) 1 58)" 0 0.3 0 || fail "--low drew no UV edge"
mv halfout/model.gltf.away halfout/model.gltf

# A heat map (adaptive sampling's ao_rays.exr): 8 rays on the left half, 64 on the right.
oiiotool --pattern constant:color=64 32x64 1 --pattern constant:color=8 64x64 1 --paste +32+0 \
    -d float -o halfout/ao_rays.exr
python3 - halfout/report.json <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["outputs"].append("ao_rays.exr")
json.dump(d, open(sys.argv[1], "w"), indent=2)
PY
expect 0 "$M" preview halfout --tile 64 --json
cp "$T/out" heat.json
tiles heat.json
read -r hx hy hw hh <<<"$(tile heat.json "ao_rays.exr rays/texel 0-64")"
[ "${hw:-} ${hh:-}" = "64 64" ] || fail "no heat tile: $(cat heat.json.tiles)"
st=$("$PROBE" stats halfout/preview.png $((hx + 40)) $((hy + 2)) 20 60  $((hx + 2)) $((hy + 2)) 20 60)
within "$(line 1 "$st")" 0.9 1 "0 1" || fail "64 rays is not yellow: $(line 1 "$st")"
within "$(line 2 "$st")" 0 0.2 || fail "8 rays is not dark: $(line 2 "$st")"

# ---------------------------------------------------------------- refusals
mkdir -p empty
expect 3 "$M" preview empty
grep -q "empty/report.json: no such file" "$T/err" || fail "no report: $(cat "$T/err")"
expect 3 "$M" preview nowhere
echo '{}' > empty/report.json
expect 3 "$M" preview empty
grep -q "not a maskbake report" "$T/err" || fail "bad report: $(cat "$T/err")"
expect 2 "$M" preview demo --tile 10
expect 2 "$M" preview demo one-too-many
cp demo/mask.png mask_before.png
expect 2 "$M" preview demo --out demo/mask.png
cmp -s mask_before.png demo/mask.png || fail "preview wrote over an input"
echo "my notes" > notes.png
expect 4 "$M" preview demo --out notes.png
[ "$(cat notes.png)" = "my notes" ] || fail "preview replaced a user file"
expect 0 "$M" preview demo --out notes.png --force
# An unreadable image names its file; nothing half-written is left behind.
cp -r demo broken
echo "not an image" > broken/mask.png
rm -f broken/preview.png
expect 3 "$M" preview broken
grep -q "broken/mask.png" "$T/err" || fail "unreadable image not named: $(cat "$T/err")"
[ ! -e broken/preview.png ] || fail "a sheet was written from a broken folder"
[ -z "$(ls -A broken | grep '\.tmp-' || true)" ] || fail "temporary files left: $(ls -A broken)"
expect 0 "$M" preview --help
grep -q "usage: maskbake preview DIR" "$T/out" || fail "--help"
echo "cli_preview: ok"
