#!/usr/bin/env bash
# cli_sources.sh - channel sources on the command line: expressions and images end to end, the
# glTF's material following the mask map's sources, the metallic note, the miss limit and
# warning, the summary line, and the flag errors of issue 13 (an unknown last option, the
# texel-total limit).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_sources

mb_fixture well
B=(bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --samples 16 --seed 5 --quiet)

stats() { mb_channel_ranges "$1"; }
channel() { stats "$1" | sed -n "$(($2 + 1))p"; }

# An image source: a painted 0.25 mask in B, its inverse as smoothness, at another size than
# the bake (resampled); with --depth 16 --no-dither every value is one code.
oiiotool --pattern constant:color=0.25 16x16 1 -d uint16 -o "$T/paint.png"
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/a" --depth 16 --no-dither --ao 1 --metallic "gamma(0.5, 2)" \
    --detail-mask "$T/paint.png" --smoothness "$T/paint.png:invert" --outputs mask,orm,gltf
[ "$(stats "$T/a/mask.png" | tr '\n' ' ')" = "16384 16384 65535 65535 16384 16384 49151 49151 " ] ||
    fail "image sources: $(stats "$T/a/mask.png" | tr '\n' ' ')"
# The ORM map shows the same sources: R the AO, G 1 - smoothness, B metallic.
[ "$(stats "$T/a/orm.png" | tr '\n' ' ')" = "65535 65535 16384 16384 16384 16384 " ] ||
    fail "orm from the same sources: $(stats "$T/a/orm.png" | tr '\n' ' ')"

# A source image is an input: an output of the same name next to it is refused, the image kept.
mkdir -p "$T/p"
cp "$T/paint.png" "$T/p/orm.png"
sum=$(cksum < "$T/p/orm.png")
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/p" --ao 1 --metallic 0 --detail-mask "$T/p/orm.png:r"
grep -q "orm.png" "$T/err" || fail "the source image is not named: $(cat "$T/err")"
[ "$(cksum < "$T/p/orm.png")" = "$sum" ] || fail "a source image was overwritten"

# Expressions of the baked AO agree with the AO itself, texel by texel (same seed, same AO).
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/b" --channels-exr --outputs mask --metallic 0
oiiotool "$T/b/ao.exr" -o "$T/raw.exr"
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/b" --channels-exr --outputs mask --metallic 0 --ao "mul(ao, invert(ao))"
python3 - "$T/raw.exr" "$T/b/ao.exr" <<'PY' || fail "mul(ao, invert(ao)) is not ao * (1 - ao)"
import subprocess, sys
def values(path):
    out = subprocess.run(["oiiotool", "--dumpdata", path], capture_output=True, text=True).stdout
    return [float(l.split(":")[1]) for l in out.splitlines() if ":" in l and "(" in l.split(":")[0]]
raw, expr = values(sys.argv[1]), values(sys.argv[2])
assert len(raw) == len(expr) == 32 * 32, (len(raw), len(expr))
assert any(0.2 < a < 0.8 for a in raw), "the AO is not varied enough to test on"
for a, e in zip(raw, expr):
    assert abs(a * (1 - a) - e) < 1e-6, (a, e)
PY

# The glTF without an ORM map takes its factors from the same constant sources.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/c" --outputs mask,gltf --metallic 0 --smoothness 0.25 --ao 1
python3 - "$T/c/model.gltf" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
m = g["materials"][0]
pbr = m["pbrMetallicRoughness"]
assert pbr["metallicFactor"] == 0 and pbr["roughnessFactor"] == 0.75, pbr
assert "metallicRoughnessTexture" not in pbr and "occlusionTexture" not in m and "images" not in g, g
assert m["extras"]["hdrp_mask_map"] == "mask.png"
PY
[ ! -s "$T/err" ] || fail "metallic was given, yet stderr says: $(cat "$T/err")"
mb_validate_gltf "$T/c/model.gltf"

# Metallic never given (and a glTF written): said once on stderr and in the report.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/d" --ao 1
[ "$(grep -c "half-metallic" "$T/err")" -eq 1 ] || fail "the metallic note: $(cat "$T/err")"
grep -q -- "--metallic 0" "$T/err" || fail "the note does not say how to set metallic"
python3 -c "import json,sys; n=json.load(open(sys.argv[1]))['notes']; assert len(n)==1 and 'half-metallic' in n[0], n" \
    "$T/d/report.json" || fail "the report lacks the metallic note"
# No glTF, no note.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/d2" --ao 1 --outputs mask
[ ! -s "$T/err" ] || fail "a note without a glTF: $(cat "$T/err")"

# The summary line states the miss and overlap percentages.
expect 0 bash -c "'$MASKBAKE' bake --low '$W/low.obj' --high '$W/high.ply' --size 16 --samples 4 --out '$T/e' --metallic 0"
grep -Eq "0\.0% missed, 0\.0% overlapping" "$T/out" || fail "summary: $(cat "$T/out")"

# Misses: a high poly that covers 90% of the low poly's area misses about 10% of its texels:
# a warning (above 1%), or exit 1 above --max-miss, naming both boxes, their size ratio and
# the distance between them; nothing is written then.
expect 0 "$MB_FIXTURES_BIN" plane "$T/plane"
printf 'v -1 0 -1\nv 1 0 -1\nv 1 0 0.8\nv -1 0 0.8\nf 1 4 3\nf 1 3 2\n' > "$T/part.obj"
P=(bake --low "$T/plane/low.obj" --high "$T/part.obj" --size 32 --samples 4 --metallic 0 --quiet)
expect 0 "$MASKBAKE" "${P[@]}" --out "$T/f"
[ "$(grep -c "warning: .*% of the covered texels .* missed the high poly" "$T/err")" -eq 1 ] ||
    fail "no single miss warning: $(cat "$T/err")"
expect 1 "$MASKBAKE" "${P[@]}" --out "$T/g" --max-miss 0.05
grep -q "more than --max-miss 0.05" "$T/err" || fail "max-miss: $(cat "$T/err")"
grep -q "spans \[-1 0 -1\]..\[1 0 1\]" "$T/err" || fail "the low poly's box is not named: $(cat "$T/err")"
grep -q "spans \[-1 0 -1\]..\[1 0 0.8\]" "$T/err" || fail "the high poly's box is not named: $(cat "$T/err")"
grep -q "size is 0.9.*x the low poly's and their centres are 0.1 apart" "$T/err" || fail "ratio/distance: $(cat "$T/err")"
[ ! -e "$T/g/mask.png" ] || fail "a failed bake wrote mask.png"
# Units: the same high poly in centimetres misses everything and says so.
printf 'v -100 50 -100\nv 100 50 -100\nv 100 50 100\nv -100 50 100\nf 1 4 3\nf 1 3 2\n' > "$T/cm.obj"
expect 1 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/cm.obj" --size 16 --samples 4 --quiet --out "$T/h"
grep -q "100.0% of the .* covered texels missed" "$T/err" && grep -q "different units" "$T/err" ||
    fail "the unit mismatch is not named: $(cat "$T/err")"

# Flag errors: exit 2, one line.
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --smoothness normal-varience
grep -qF "unknown signal 'normal-varience' (did you mean 'normal-variance'?)" "$T/err" || fail "typo: $(cat "$T/err")"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --bogus
grep -qF "unknown option '--bogus'" "$T/err" || fail "an unknown last option: $(cat "$T/err")"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --smoothnes 0.5
grep -qF "did you mean '--smoothness'" "$T/err" || fail "a misspelt option: $(cat "$T/err")"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --samples
grep -qF -- "--samples needs a value" "$T/err" || fail "a value missing: $(cat "$T/err")"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --size 65536
grep -qF "65536 x 65536 is 4294967296 texels; a bake holds at most 2147483648" "$T/err" || fail "size: $(cat "$T/err")"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --outputs mask,nrmal
grep -qF "unknown output 'nrmal' (did you mean 'normal'?)" "$T/err" || fail "outputs: $(cat "$T/err")"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --detail-normal "min(ao, 1)"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --normal-convention up
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --base-smoothness 2
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/x" --max-miss -1
expect 3 "$MASKBAKE" "${B[@]}" --out "$T/x" --detail-mask "$T/absent.png"
grep -qF -- "--detail-mask: $T/absent.png: cannot read image" "$T/err" || fail "a missing image: $(cat "$T/err")"
[ ! -e "$T/x" ] || fail "a refused bake created its output directory"
# --help is generated from the option table: every flag is there.
expect 0 "$MASKBAKE" bake --help
for f in --job --detail-normal --base-smoothness --normal-convention --outputs --max-miss --supersample; do
    grep -q -- "$f" "$T/out" || fail "--help lacks $f"
done

mb_finish
echo "cli_sources: ok"
