#!/usr/bin/env bash
# cli_gltf_load.sh - the glTF loader as a user meets it through `maskbake info` and `bake`:
# unsupported required extensions named with the fix, files that are not files (FIFOs never
# block), a missing .bin named, gltfpack-style quantized UVs shown through their
# KHR_texture_transform, and --uv-set. Every input is generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-gltf-load

python3 - "$T" <<'PY'
import base64, json, struct, sys
T = sys.argv[1]

def gltf(doc, blob):
    doc["buffers"] = [{"byteLength": len(blob),
                       "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}]
    return json.dumps(doc)

def glb(doc, blob):
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body

# Draco, as Khronos' Duck/glTF-Draco stores it: accessors without bufferViews.
draco = {"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
         "extensionsRequired": ["KHR_draco_mesh_compression"], "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "extensions": {
             "KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}}]}],
         "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                       {"componentType": 5123, "count": 3, "type": "SCALAR"}],
         "bufferViews": [{"buffer": 0, "byteLength": 16}], "buffers": [{"byteLength": 16}]}
open(T + "/draco.glb", "wb").write(glb(draco, b"\x11" * 16))
draco["buffers"] = [{"byteLength": 16, "uri": "Duck0.bin"}]
open(T + "/draco.gltf", "w").write(json.dumps(draco))

# gltfpack's quantized UVs: u16 normalized in [0, 4095], scaled back by the transform.
pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
uv = struct.pack("<6H", 0, 0, 4095, 0, 0, 4095)
uv1 = struct.pack("<6f", 0.5, 0.5, 0.75, 0.5, 0.5, 0.75)
k = 65535.0 / 4095.0
duck = {"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_mesh_quantization", "KHR_texture_transform"],
        "extensionsRequired": ["KHR_mesh_quantization", "KHR_texture_transform"],
        "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "materials": [{"name": "duck", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": {
            "KHR_texture_transform": {"offset": [0, 0], "scale": [k, k]}}}}}],
        "textures": [{"source": 0}], "images": [{"uri": "DuckCM.png"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 2}, "material": 0}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5123, "normalized": True, "count": 3, "type": "VEC2"},
                      {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 24}]}
open(T + "/duck_q.gltf", "w").write(gltf(duck, pos + uv + uv1))

# A .gltf whose .bin is gone.
plain = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
         "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
         "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": [{"byteLength": 36, "uri": "model.bin"}]}
open(T + "/nobin.gltf", "w").write(json.dumps(plain))
PY

draco_msg="uses KHR_draco_mesh_compression, which maskbake does not decode: re-export the file without Draco compression"
one_line_error 3 "$T/draco.glb: $draco_msg" "$MASKBAKE" info "$T/draco.glb"
one_line_error 3 "$T/draco.gltf: $draco_msg" "$MASKBAKE" info "$T/draco.gltf"
one_line_error 3 "$T/nobin.gltf: buffer 0 file $T/model.bin is missing" "$MASKBAKE" info "$T/nobin.gltf"

# Files that are not mesh files; a FIFO must fail at once, never wait for a writer.
mkfifo "$T/pipe.glb" "$T/pipe.obj"
for f in pipe.glb pipe.obj; do
    one_line_error 3 "is a FIFO" timeout 20 "$MASKBAKE" info "$T/$f"
done
: > "$T/empty.gltf"
one_line_error 3 "$T/empty.gltf: is empty (0 bytes)" "$MASKBAKE" info "$T/empty.gltf"
mkdir "$T/folder.glb"
one_line_error 3 "is a directory" "$MASKBAKE" info "$T/folder.glb"
one_line_error 3 "is a FIFO" timeout 20 "$MASKBAKE" bake --low "$T/pipe.glb" --high "$T/pipe.obj" --out "$T/bakeout" --size 16

# Quantized UVs come back to [0, 1] through the base-colour texture's transform; --uv-set 1.
expect 0 "$MASKBAKE" info --json "$T/duck_q.gltf"
cp "$T/out" "$T/duck0.json"
expect 0 "$MASKBAKE" info --json --uv-set 1 "$T/duck_q.gltf"
cp "$T/out" "$T/duck1.json"
python3 - "$T/duck0.json" "$T/duck1.json" <<'PY'
import json, sys
d0, d1 = (json.load(open(p)) for p in sys.argv[1:3])
def check(cond, what):
    if not cond:
        sys.exit("FAIL: %s (got %s / %s)" % (what, json.dumps(d0), json.dumps(d1)))
check(d0["uv_set"] == 0 and d1["uv_set"] == 1, "uv_set reported")
check(all(abs(a - b) < 1e-6 for a, b in zip(d0["uv_max"], [1, 1])), "set 0 dequantized to [0, 1]")
m0, m1 = d0["materials"][0], d1["materials"][0]
check(m0["uv_texture"] == "baseColorTexture" and m0["uv_texture_set"] == 0, "texture named")
check(m0["uv_transform"] is not None and abs(m0["uv_transform"][0] - 65535 / 4095) < 1e-4, "transform reported")
check(m0["triangles"] == 1, "triangles per material")
check(m1["uv_transform"] is None, "set 1 is not transformed (the texture samples set 0)")
check(abs(d1["uv_max"][0] - 0.75) < 1e-6 and abs(d1["uv_min"][1] - 0.5) < 1e-6, "set 1 read")
PY
expect 0 "$MASKBAKE" info "$T/duck_q.gltf"
grep -q "uv: baseColorTexture (TEXCOORD_0), KHR_texture_transform applied" "$T/out" || fail "text lacks the transform: $(cat "$T/out")"
one_line_error 3 "has no UV set 2" "$MASKBAKE" info --uv-set 2 "$T/duck_q.gltf"
expect 2 "$MASKBAKE" info --uv-set x "$T/duck_q.gltf"
# A sparse count outside 1..count and unsigned-int positions are invalid glTF (fuzzer finds).
one_line_error 3 "sparse count" "$MASKBAKE" info "$MB_SOURCE_DIR/tests/regressions/gltf/sparse-count-huge.gltf"
one_line_error 3 "POSITION has componentType 5125" "$MASKBAKE" info "$MB_SOURCE_DIR/tests/regressions/gltf/component-type-wrong.gltf"
echo "cli_gltf_load: ok"
