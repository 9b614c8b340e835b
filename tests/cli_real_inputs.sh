#!/usr/bin/env bash
# cli_real_inputs.sh - inputs as real exports give them: a low poly exported Y-up against a Z-up
# high poly (the miss message suggests the axis turn). Every input is generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-real-inputs

# A box 2 x 1.2 x 0.5 (Z-up: long in X, up in Z ... as written) and the same box turned 90
# degrees about X (y, z) -> (-z, y) as a Y-up export writes it, with a UV square per face.
python3 - "$T" <<'PY'
import sys
T = sys.argv[1]
def box(path, sx, sy, sz, uvs):
    corners = [(x, y, z) for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    out = ["v %g %g %g" % c for c in corners]
    if uvs:
        out += ["vt %g %g" % ((f % 3) / 3 + du / 3.2, (f // 3) / 2 + dv / 2.2) for f in range(6) for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1))]
        out += ["f " + " ".join("%d/%d" % (v + 1, 4 * i + k + 1) for k, v in enumerate(f)) for i, f in enumerate(faces)]
    else:
        out += ["f " + " ".join(str(v + 1) for v in f) for f in faces]
    open(path, "w").write("\n".join(out) + "\n")
box(T + "/high_zup.obj", 1.0, 0.6, 0.25, False)
box(T + "/low_yup.obj", 1.0, 0.25, 0.6, True)
PY
rc=0
"$MASKBAKE" bake --low "$T/low_yup.obj" --high "$T/high_zup.obj" --out "$T/turned" --size 32 --samples 4 \
    >"$T/out" 2>"$T/err" || rc=$?
grep -q "match under a 90-degree turn about X (a Y-up mesh against a Z-up one)" "$T/err" ||
    fail "no axis hint (exit $rc): $(cat "$T/err")"

# A ZBrush sculpt with polypaint: a plane of 4 x 4 vertices, its #MRGB block after the vertices
# (mask 0x40, colour ff8000), baked onto a plane low poly: vertex-color.a is the mask, .r/.g the
# colour (the mask map's B and R read them).
python3 - "$T" <<'PY'
import sys
T = sys.argv[1]
v = ["v %g %g 0" % (x / 3.0 - 0.5, y / 3.0 - 0.5) for y in range(4) for x in range(4)]
f = ["f %d %d %d\nf %d %d %d" % (a, a + 1, a + 5, a, a + 5, a + 4) for a in (1 + x + 4 * y for y in range(3) for x in range(3))]
open(T + "/sculpt.obj", "w").write("\n".join(v) + "\n#MRGB " + "40ff8000" * 16 + "\n" + "\n".join(f) + "\n")
open(T + "/plane.obj", "w").write("v -0.4 -0.4 0\nv 0.4 -0.4 0\nv 0.4 0.4 0\nv -0.4 0.4 0\n"
                                  "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")
PY
expect 0 "$MASKBAKE" bake --low "$T/plane.obj" --high "$T/sculpt.obj" --out "$T/paint" --size 16 --samples 4 \
    --metallic vertex-color.r --detail-mask vertex-color.a --outputs mask
read -r r g b a <<<"$(mb_pixel "$T/paint/mask.png" 8 8)"
[ "$r" = 255 ] && [ "$b" = 64 ] || fail "polypaint not baked: mask.png (8, 8) = $r $g $b $a, expected R 255 (red), B 64 (mask 0x40)"

# glTF: Draco listed only in extensionsUsed, with no uncompressed data (named, not "accessor[0]
# invalid bufferView"), and a TRIANGLES primitive of 35 vertices (named, not cut silently).
python3 - "$T" <<'PY'
import base64, json, struct, sys
T = sys.argv[1]
acc = {"componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}
draco = {"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"], "scenes": [{"nodes": [0]}],
         "nodes": [{"mesh": 0}], "accessors": [acc], "bufferViews": [{"buffer": 0, "byteLength": 4}],
         "buffers": [{"byteLength": 4, "uri": "data:application/octet-stream;base64,AAAAAA=="}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "extensions": {"KHR_draco_mesh_compression":
                                     {"bufferView": 0, "attributes": {"POSITION": 0}}}}]}]}
open(T + "/draco.gltf", "w").write(json.dumps(draco))
pos = b"".join(struct.pack("<3f", i % 5, i // 5, 0) for i in range(35))
cut = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": 35, "type": "VEC3", "min": [0, 0, 0], "max": [4, 6, 0]}],
       "bufferViews": [{"buffer": 0, "byteLength": len(pos)}],
       "buffers": [{"byteLength": len(pos), "uri": "data:application/octet-stream;base64," + base64.b64encode(pos).decode()}],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 4}]}]}
open(T + "/cut.gltf", "w").write(json.dumps(cut))
PY
expect 3 "$MASKBAKE" info "$T/draco.gltf"
grep -q "draco.gltf: mesh 0 primitive 0 is compressed with KHR_draco_mesh_compression (listed in extensionsUsed)" "$T/err" ||
    fail "Draco not named: $(cat "$T/err")"
expect 3 "$MASKBAKE" info "$T/cut.gltf"
grep -q "cut.gltf: mesh 0 primitive 0: a TRIANGLES primitive of 35 vertices, not a multiple of 3" "$T/err" ||
    fail "a count of 35 not named: $(cat "$T/err")"
