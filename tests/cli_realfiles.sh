#!/usr/bin/env bash
# cli_realfiles.sh - bakes of files shaped like real exporters' output: a glTF whose lightmap
# set TEXCOORD_1 differs from TEXCOORD_0 (--uv-set). Every input is generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-realfiles

# A quad whose TEXCOORD_0 fills the left half of the atlas and TEXCOORD_1 (a lightmap set) all
# of it; a third triangle-free set does not exist.
python3 - "$T" <<'PY'
import base64, json, struct, sys
T = sys.argv[1]
pos = struct.pack("<12f", -1, 0, -1, 1, 0, -1, 1, 0, 1, -1, 0, 1)
uv0 = struct.pack("<8f", 0, 0, 0.5, 0, 0.5, 1, 0, 1)
uv1 = struct.pack("<8f", 0, 0, 1, 0, 1, 1, 0, 1)
idx = struct.pack("<6H", 0, 2, 1, 0, 3, 2)
blob = pos + uv0 + uv1 + idx
doc = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 2}, "indices": 3}]}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 0, 1]},
                     {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                     {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
                     {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}],
       "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                       {"buffer": 0, "byteOffset": 80, "byteLength": 32}, {"buffer": 0, "byteOffset": 112, "byteLength": 12}],
       "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}]}
open(T + "/lightmap.gltf", "w").write(json.dumps(doc))

# Two quads side by side, each its own material laid over the whole UV square, as FlightHelmet's
# five materials are: one atlas would overlap wholesale.
pos = struct.pack("<24f", -2, 0, -1, 0, 0, -1, 0, 0, 1, -2, 0, 1, 0, 0, -1, 2, 0, -1, 2, 0, 1, 0, 0, 1)
uv = struct.pack("<16f", *([0, 0, 1, 0, 1, 1, 0, 1] * 2))
idx = struct.pack("<12H", 0, 2, 1, 0, 3, 2, 4, 6, 5, 4, 7, 6)
blob = pos + uv + idx
doc = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
       "materials": [{"name": "left"}, {"name": "right"}],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0},
                                  {"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 3, "material": 1}]}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [-2, 0, -1], "max": [2, 0, 1]},
                     {"bufferView": 1, "componentType": 5126, "count": 8, "type": "VEC2"},
                     {"bufferView": 2, "byteOffset": 0, "componentType": 5123, "count": 6, "type": "SCALAR"},
                     {"bufferView": 2, "byteOffset": 12, "componentType": 5123, "count": 6, "type": "SCALAR"}],
       "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 96}, {"buffer": 0, "byteOffset": 96, "byteLength": 64},
                       {"buffer": 0, "byteOffset": 160, "byteLength": 24}],
       "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}]}
open(T + "/two_sets.gltf", "w").write(json.dumps(doc))
PY

# covered FILE : the covered texel count of a bake's summary line.
covered() { sed -n 's/.*, \([0-9]*\) of [0-9]* texels covered.*/\1/p' "$1"; }

bake_set() {
    expect 0 "$MASKBAKE" bake --low "$T/lightmap.gltf" --high "$T/lightmap.gltf" --out "$T/set$1" --size 32 \
        --samples 4 --metallic 0 --uv-set "$1"
}
bake_set 0
c0=$(covered "$T/out")
bake_set 1
c1=$(covered "$T/out")
[ "$c0" -eq 512 ] && [ "$c1" -eq 1024 ] || fail "set 0 should cover half of 32x32 and set 1 all of it: $c0, $c1"

# The exported glTF keeps TEXCOORD_0 as it was, carries the baked set as TEXCOORD_1, and its
# textures sample texCoord 1; set 0's export has one set and no texCoord.
python3 - "$T/set0/model.gltf" "$T/set1/model.gltf" <<'PY'
import json, os, struct, sys
def load(path):
    d = json.load(open(path))
    blob = open(os.path.join(os.path.dirname(path), d["buffers"][0]["uri"]), "rb").read()
    def read(i):
        a = d["accessors"][i]; v = d["bufferViews"][a["bufferView"]]
        n = {"VEC2": 2, "VEC3": 3}[a["type"]] * a["count"]
        return struct.unpack_from("<%df" % n, blob, v.get("byteOffset", 0) + a.get("byteOffset", 0))
    return d, read
def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)
d0, _ = load(sys.argv[1])
d1, read = load(sys.argv[2])
a0 = d0["meshes"][0]["primitives"][0]["attributes"]
check("TEXCOORD_1" not in a0, "set 0 export has only TEXCOORD_0")
check(all(d0["materials"][0][k].get("texCoord", 0) == 0 for k in ("occlusionTexture", "normalTexture")), "set 0 texCoord 0")
a1 = d1["meshes"][0]["primitives"][0]["attributes"]
check("TEXCOORD_0" in a1 and "TEXCOORD_1" in a1 and "TEXCOORD_2" not in a1, "sets 0 and 1 written: %s" % a1)
m = d1["materials"][0]
check(m["occlusionTexture"].get("texCoord") == 1 and m["normalTexture"].get("texCoord") == 1
      and m["pbrMetallicRoughness"]["metallicRoughnessTexture"].get("texCoord") == 1, "textures sample set 1: %s" % m)
pos, t0, t1 = read(a1["POSITION"]), read(a1["TEXCOORD_0"]), read(a1["TEXCOORD_1"])
for i in range(len(pos) // 3):
    x, z = pos[3 * i], pos[3 * i + 2]
    u1, v1 = (x + 1) / 2, (z + 1) / 2  # the fixture's set 1 is the quad's own square
    check(abs(t1[2 * i] - u1) < 1e-6 and abs(t1[2 * i + 1] - v1) < 1e-6, "TEXCOORD_1 of vertex %d" % i)
    check(abs(t0[2 * i] - u1 / 2) < 1e-6 and abs(t0[2 * i + 1] - v1) < 1e-6, "TEXCOORD_0 of vertex %d" % i)
PY
mb_validate_gltf "$T/set1/model.gltf"

# The PNG maps carry no colour-space chunk (docs/formats.md: "PNG colour space"): glTF says readers must
# ignore one, and libpng-based importers that honour gAMA 1.0 would re-encode the data.
python3 - "$T"/set1/*.png <<'PY'
import struct, sys
for path in sys.argv[1:]:
    d = open(path, "rb").read()
    if d[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit("FAIL: %s is not a PNG" % path)
    i, types = 8, []
    while i < len(d):
        n, = struct.unpack(">I", d[i:i + 4])
        types.append(d[i + 4:i + 8].decode("latin-1"))
        i += 12 + n
    bad = [t for t in types if t in ("gAMA", "sRGB", "iCCP", "cHRM", "cICP")]
    if bad or types[-1] != "IEND":
        sys.exit("FAIL: %s has chunks %s" % (path, types))
PY

# A set the file lacks, and a set past glTF's, fail before any output.
expect 3 "$MASKBAKE" bake --low "$T/lightmap.gltf" --high "$T/lightmap.gltf" --out "$T/set2" --size 32 --uv-set 2
grep -q "has no UV set 2" "$T/err" || fail "set 2: $(cat "$T/err")"
[ ! -e "$T/set2/mask.png" ] || fail "set 2 wrote a mask"
expect 2 "$MASKBAKE" bake --low "$T/lightmap.gltf" --out "$T/set256" --uv-set 256

# Materials sharing one UV square: without --material the overlap is warned about once, with
# the fix; --material bakes one material's triangles, by name or index, and exports only them.
expect 0 "$MASKBAKE" bake --low "$T/two_sets.gltf" --high "$T/two_sets.gltf" --out "$T/mat_all" --size 32 \
    --samples 4 --metallic 0
[ "$(grep -c "covered by more than one triangle" "$T/err")" -eq 1 ] || fail "no single overlap warning: $(cat "$T/err")"
grep -q "2 materials may each use the whole UV square: bake one set of maps per material with --per-material, or one material with --material NAME|INDEX" "$T/err" ||
    fail "the warning lacks the fix: $(cat "$T/err")"
grep -q "100.0% overlapping" "$T/out" || fail "summary: $(cat "$T/out")"
for sel in right 1; do
    expect 0 "$MASKBAKE" bake --low "$T/two_sets.gltf" --high "$T/two_sets.gltf" --out "$T/mat_$sel" --size 32 \
        --samples 4 --metallic 0 --material "$sel"
    ! grep -q "more than one triangle" "$T/err" || fail "--material $sel still warns: $(cat "$T/err")"
    grep -q "1024 of 1024 texels covered (0.0% missed, 0.0% overlapping)" "$T/out" || fail "--material $sel: $(cat "$T/out")"
    python3 - "$T/mat_$sel/model.gltf" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
pos = d["accessors"][d["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
if not (len(d["materials"]) == 1 and d["materials"][0]["name"] == "right" and pos["min"][0] == 0 and pos["max"][0] == 2
        and pos["count"] == 4):
    sys.exit("FAIL: the export should hold the right quad only: %s %s" % (d["materials"], pos))
PY
    mb_validate_gltf "$T/mat_$sel/model.gltf"
done
cmp -s "$T/mat_right/mask.png" "$T/mat_1/mask.png" || fail "--material right and 1 differ"
expect 3 "$MASKBAKE" bake --low "$T/two_sets.gltf" --high "$T/two_sets.gltf" --out "$T/mat_x" --size 32 --material nope
grep -q "has no material 'nope' (its materials: 0 'left', 1 'right')" "$T/err" || fail "unknown material: $(cat "$T/err")"
[ "$(wc -l <"$T/err")" -eq 1 ] || fail "not one line: $(cat "$T/err")"
expect 3 "$MASKBAKE" bake --low "$T/lightmap.gltf" --high "$T/lightmap.gltf" --out "$T/mat_y" --size 32 --material 0
grep -q "has no materials" "$T/err" || fail "material of a mesh without: $(cat "$T/err")"

echo "cli_realfiles: ok"
