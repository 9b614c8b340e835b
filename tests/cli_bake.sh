#!/usr/bin/env bash
# cli_bake.sh - `maskbake bake` end to end on the well fixture: outputs, report, progress,
# exit codes, overwrite refusal and thread-count independence.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_bake

mb_fixture well
LOW="$W/low.obj"
HIGH="$W/high.ply"
B=(bake --low "$LOW" --high "$HIGH" --size 64 --samples 32 --quiet)

# A plain bake: exit 0, every output present, nothing temporary left behind.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/a" --threads 1
for f in mask.png orm.png normal.png model.gltf model.bin report.json; do
    [ -s "$T/a/$f" ] || fail "missing output $f"
done
if ls -a "$T/a" | grep -q '\.tmp-'; then fail "temporary file left behind"; fi
[ ! -s "$T/out" ] || fail "--quiet printed: $(cat "$T/out")"

# report.json: the documented keys, with values that agree with the options.
python3 - "$T/a/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
for k in ["texels", "covered_texels", "miss_texels", "overlap_texels", "rays", "seconds",
          "peak_rss_bytes", "threads", "seed", "version", "inputs", "outputs", "options"]:
    assert k in r, k
for k in ["projection", "ao"]:
    assert k in r["rays"], k
for k in ["load", "scene_build", "bake", "padding", "write", "total"]:
    assert k in r["seconds"] and r["seconds"][k] >= 0, k
for k in ["width", "height", "samples", "ao_distance", "ray_front", "ray_back", "supersample",
          "padding", "floor", "channels"]:
    assert k in r["options"], k
o = r["options"]
assert o["width"] == 64 and o["height"] == 64 and o["samples"] == 32, o
assert r["texels"] == 64 * 64
assert 0 < r["covered_texels"] <= r["texels"]
assert r["miss_texels"] == 0, r["miss_texels"]
assert r["rays"]["ao"] == 32 * r["covered_texels"], r["rays"]
assert r["threads"] == 1
assert o["channels"]["ao"] == "ao" and o["channels"]["metallic"] == 0.5, o["channels"]
assert o["ao_distance"] > 0
assert r["inputs"]["low"].endswith("low.obj") and r["inputs"]["cage"] is None
assert any(p.endswith("mask.png") for p in r["outputs"])
PY

# The exported glTF (with its .bin and the three images it references) passes the Khronos
# validator, when the validator is installed (scripts/node).
mb_validate_gltf "$T/a/model.gltf"

# Same bake with 2 threads (and another tile size): the same bytes.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/b" --threads 2 --tile-size 16
cmp "$T/a/mask.png" "$T/b/mask.png" || fail "mask.png differs between 1 and 2 threads"
cmp "$T/a/orm.png" "$T/b/orm.png" || fail "orm.png differs between 1 and 2 threads"
cmp "$T/a/normal.png" "$T/b/normal.png" || fail "normal.png differs between 1 and 2 threads"
# With 2 threads the three maps are encoded at once (pack/outputs.c); 3 threads for 3 files too.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/c" --threads 3
for f in mask.png orm.png normal.png model.bin; do
    cmp "$T/a/$f" "$T/c/$f" || fail "$f differs between 1 and 3 threads"
done

# A constant AO: no AO rays; unlimited AO distance reported as null; EXR channels and GLB.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/c" --ao 0.25 --ao-distance 0 --channels-exr --glb --outputs mask,orm,gltf
for f in mask.png orm.png model.glb ao.exr coverage.exr miss.exr report.json; do
    [ -s "$T/c/$f" ] || fail "missing output $f with --channels-exr --glb"
done
python3 - "$T/c/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["rays"]["ao"] == 0 and r["rays"]["projection"] == 0, r["rays"]
assert r["options"]["ao_distance"] is None
assert r["options"]["channels"]["ao"] == 0.25
PY

# --progress=json: every line on stderr is a JSON object with the documented fields.
expect 0 "$MASKBAKE" bake --low "$LOW" --high "$HIGH" --size 64 --samples 32 --out "$T/d" --progress=json
python3 - "$T/err" <<'PY'
import json, sys
lines = [l for l in open(sys.argv[1]).read().splitlines() if l.strip()]
assert lines, "no progress lines"
stages = set()
highest = {}
for l in lines:
    j = json.loads(l)
    if set(j) in ({"note"}, {"warning"}):  # notes and warnings are JSON lines too
        continue
    assert set(j) == {"stage", "fraction", "elapsed", "eta"}, j
    assert 0 <= j["fraction"] <= 1 and j["elapsed"] >= 0
    assert j["fraction"] >= highest.get(j["stage"], 0), ("progress went backwards", j)
    highest[j["stage"]] = j["fraction"]
    stages.add(j["stage"])
assert "bake" in stages, stages
assert any(json.loads(l).get("stage") == "bake" and json.loads(l)["fraction"] == 1 for l in lines)
PY
[ -s "$T/out" ] || fail "no summary line without --quiet"

# Usage errors: exit 2.
expect 2 "$MASKBAKE" bake --high "$HIGH" --out "$T/e"
grep -q -- "--low" "$T/err" || fail "missing --low not named: $(cat "$T/err")"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/e" --samples zero
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/e" --metallic 2
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/e" --bogus
expect 0 "$MASKBAKE" bake --help
grep -q -- "--supersample" "$T/out" || fail "--help lacks --supersample"

# Bad input: exit 3, one line naming the file.
expect 3 "$MASKBAKE" bake --low "$LOW" --high "$T/nonexistent.ply" --out "$T/f" --size 16 --quiet
grep -q "nonexistent.ply" "$T/err" || fail "missing high not named: $(cat "$T/err")"
[ "$(wc -l < "$T/err")" -eq 1 ] || fail "error is not one line: $(cat "$T/err")"
expect 3 "$MASKBAKE" "${B[@]}" --out "$T/f" --cage "$HIGH"
grep -q "high.ply" "$T/err" || fail "bad cage not named: $(cat "$T/err")"
# A bake that fails after creating its output folders (here on a broken high poly, read after
# they are made) removes the ones it made, and only those.
printf 'v 0 0 0\nv 1 0 0\nf 1 2 3\n' >"$T/broken.obj"
expect 3 "$MASKBAKE" "${B[@]/$HIGH/$T/broken.obj}" --out "$T/made/for/it"
grep -q "broken.obj" "$T/err" || fail "broken high not named: $(cat "$T/err")"
[ ! -e "$T/made" ] || fail "a failed bake left the folders it made: $(find "$T/made")"
expect 3 "$MASKBAKE" "${B[@]/$HIGH/$T/broken.obj}" --out "$T/made2/for/it/"
[ ! -e "$T/made2" ] || fail "a failed bake into DIR/ left the folders it made: $(find "$T/made2")"
mkdir -p "$T/theirs"
expect 3 "$MASKBAKE" "${B[@]/$HIGH/$T/broken.obj}" --out "$T/theirs/new"
[ -d "$T/theirs" ] && [ ! -e "$T/theirs/new" ] || fail "a failed bake removed a folder it did not make"

# Unwritable output: exit 4 (a parent that is a regular file; a directory under /proc). Missing
# parents are created (tests/cli_numerics.sh).
touch "$T/regular"
expect 4 "$MASKBAKE" "${B[@]}" --out "$T/regular/sub"
expect 4 "$MASKBAKE" "${B[@]}" --out /proc/maskbake-test-out

# An output that would overwrite an input is refused (exit 2) and the input survives.
mkdir -p "$T/g"
cp "$LOW" "$T/g/model.gltf"
cp "$HIGH" "$T/g/high.ply"
sum_before=$(cksum < "$T/g/model.gltf")
expect 2 "$MASKBAKE" bake --low "$T/g/model.gltf" --high "$T/g/high.ply" --out "$T/g" --size 16 --quiet
grep -q "overwrite" "$T/err" || fail "overwrite refusal not explained: $(cat "$T/err")"
[ "$(cksum < "$T/g/model.gltf")" = "$sum_before" ] || fail "input was modified"
# ... also through a symlinked output directory.
ln -s "$T/g" "$T/glink"
expect 2 "$MASKBAKE" bake --low "$T/g/model.gltf" --high "$T/g/high.ply" --out "$T/glink" --size 16 --quiet

# --depth 16 writes 16-bit PNGs; --no-dither makes a constant channel a single code value.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/h" --depth 16 --no-dither --metallic 0.25
oiiotool --info "$T/h/mask.png" | grep -q "uint16" || fail "--depth 16 did not write uint16"
oiiotool --iconfig oiio:UnassociatedAlpha 1 "$T/h/mask.png" --printstats > "$T/stats"
grep "Stats Min" "$T/stats" | grep -q "^ *Stats Min: 16384 " || fail "metallic 0.25 not in R: $(grep Min "$T/stats")"
grep "Stats Max" "$T/stats" | grep -q "^ *Stats Max: 16384 " || fail "undithered R not constant: $(grep Max "$T/stats")"
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/h" --depth 12

# --png-compression: level 1 writes the same pixels as the default in larger files; out of
# 1..9 is a usage error.
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/pc1" --png-compression 1
expect 0 "$MASKBAKE" "${B[@]}" --out "$T/pc6"
for f in mask orm normal; do
    expect 0 "$MASKBAKE" compare "$T/pc1/$f.png" "$T/pc6/$f.png" --max-abs 0
    [ "$(stat -c %s "$T/pc1/$f.png")" -ge "$(stat -c %s "$T/pc6/$f.png")" ] || fail "$f.png: level 1 smaller than 6"
done
expect 2 "$MASKBAKE" "${B[@]}" --out "$T/pc0" --png-compression 0
grep -q "png-compression" "$T/err" || fail "bad --png-compression not named: $(cat "$T/err")"

# The row filters: the data maps (mask, ORM) are stored unfiltered, every row's filter byte 0;
# the normal map keeps libpng's choice per row, which filters its smooth rows. Decoded here
# with zlib alone, so the check does not depend on the reader maskbake writes with.
python3 - "$T/pc6" <<'PY' || fail "PNG row filters"
import struct, sys, zlib
def filters(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, hdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, color = hdr[:4]
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[color]
    raw = zlib.decompress(idat)
    stride = 1 + w * channels * depth // 8
    assert len(raw) == stride * h, path
    return {raw[y * stride] for y in range(h)}
d = sys.argv[1]
for name in ("mask", "orm"):
    assert filters("%s/%s.png" % (d, name)) == {0}, (name, filters("%s/%s.png" % (d, name)))
assert filters(d + "/normal.png") - {0}, "normal.png: every row unfiltered"
PY

echo "cli_bake: ok"
