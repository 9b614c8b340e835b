#!/usr/bin/env bash
# cli_gltf_schema.sh - glTF that breaks the schema but still reads as it says loads with a
# warning naming the rule (accessor component types per attribute, POSITION's min/max, a
# byteStride smaller than the element), said once a rule on the log and listed in report.json's
# input_warnings (a batch's shared high poly: once on its stderr); KHR_mesh_quantization's types
# warn nothing; what cannot be read right stays
# exit 3. Every input is a small glTF generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-gltf-schema

python3 - "$T" <<'PY'
import base64, copy, json, struct, sys
T = sys.argv[1]

# A unit quad in z = 0, +z normals, UVs over the square, two triangles; every accessor valid.
def quad():
    pos = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
    nrm = struct.pack("<12f", *([0, 0, 1] * 4))
    uv = struct.pack("<8f", 0, 1, 1, 1, 1, 0, 0, 0)
    idx = struct.pack("<6H", 0, 1, 2, 0, 2, 3)
    views = [pos, nrm, uv, idx]
    doc = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                       "indices": 3}]}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1, 1, 0]},
                         {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
                         {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
                         {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}]}
    return doc, views

def write(name, doc, views):
    blob, bv = b"", []
    for v in views:
        bv.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(v)})
        blob += v + b"\0" * (-len(v) % 4)
    for i, extra in enumerate(doc.pop("_view_extra", [{}] * len(views))):
        bv[i].update(extra)
    doc["bufferViews"] = bv
    doc["buffers"] = [{"byteLength": len(blob),
                       "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}]
    open("%s/%s.gltf" % (T, name), "w").write(json.dumps(doc))

doc, views = quad()
write("valid", copy.deepcopy(doc), views)

# TEXCOORD_0 as plain (not normalized) unsigned bytes: the values read are 0 and 1 all the same.
d, v = quad()
d["accessors"][2].update(componentType=5121)
v[2] = bytes([0, 1, 1, 1, 1, 0, 0, 0])
write("uv_ubyte", d, v)

# The same with KHR_mesh_quantization, which allows it: no warning.
d, v = quad()
d["accessors"][2].update(componentType=5121)
v[2] = bytes([0, 1, 1, 1, 1, 0, 0, 0])
d["extensionsUsed"] = d["extensionsRequired"] = ["KHR_mesh_quantization"]
write("uv_ubyte_quantized", d, v)

# NORMAL as normalized shorts without KHR_mesh_quantization.
d, v = quad()
d["accessors"][1].update(componentType=5122, normalized=True)
v[1] = struct.pack("<12h", *([0, 0, 32767] * 4)) + b""
write("normal_short", d, v)

# POSITION as shorts without KHR_mesh_quantization.
d, v = quad()
d["accessors"][0].update(componentType=5122)
v[0] = struct.pack("<12h", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
write("position_short", d, v)

# POSITION without min and max.
d, v = quad()
del d["accessors"][0]["min"], d["accessors"][0]["max"]
write("position_no_minmax", d, v)

# NORMAL's view with byteStride 4, smaller than its 12-byte elements: they overlap.
d, v = quad()
v[1] = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
d["_view_extra"] = [{}, {"byteStride": 4}, {}, {}]
write("stride_small", d, v)

# Two primitives breaking one rule: said once, with the other place counted.
d, v = quad()
d["accessors"][2].update(componentType=5121)
v[2] = bytes([0, 1, 1, 1, 1, 0, 0, 0])
d["meshes"][0]["primitives"].append(dict(d["meshes"][0]["primitives"][0]))
write("uv_ubyte_twice", d, v)

# The indices' view with a byteStride (glTF forbids one on index views): 4, the element size.
d, v = quad()
d["accessors"][3].update(componentType=5125)
v[3] = struct.pack("<6I", 0, 1, 2, 0, 2, 3)
d["_view_extra"] = [{}, {}, {}, {"byteStride": 4}]
write("index_stride", d, v)

# POSITION's min and max not the data's bounds (max z 0.5, the data's 0).
d, v = quad()
d["accessors"][0]["max"] = [1, 1, 0.5]
write("minmax_wrong", d, v)

# Optional properties of the wrong JSON type, which tinygltf reads as their defaults: an
# accessor's byteOffset as a string or as 0.0 (a fractional number), a node's name as a number.
d, v = quad()
d["accessors"][2]["byteOffset"] = "0"
write("type_offset_string", d, v)
d, v = quad()
d["nodes"][0]["name"] = 7
write("type_name_number", d, v)
d, v = quad()
d["accessors"][2]["byteOffset"] = 0.0
write("type_offset_float", d, v)
d, v = quad()
d["meshes"][0]["primitives"][0]["material"] = "0"
write("type_material_string", d, v)

# What stays an error: a material that does not exist, float indices, 5 indices of TRIANGLES.
d, v = quad()
d["meshes"][0]["primitives"][0]["material"] = 3
write("material_missing", d, v)
d, v = quad()
d["accessors"][3].update(componentType=5126, count=6)
v[3] = struct.pack("<6f", 0, 1, 2, 0, 2, 3)
write("indices_float", d, v)
d, v = quad()
d["accessors"][3].update(count=5)
write("indices_five", d, v)
PY

# info: no warning for a valid file or a quantized one; one line naming the rule otherwise.
for f in valid uv_ubyte_quantized; do
    expect 0 "$MASKBAKE" info "$T/$f.gltf"
    [ ! -s "$T/err" ] || fail "$f.gltf: warned: $(cat "$T/err")"
done
check_warning() { # FILE FRAGMENT
    expect 0 "$MASKBAKE" info "$T/$1.gltf"
    [ "$(wc -l <"$T/err")" -eq 1 ] || fail "$1.gltf: not one warning line: $(cat "$T/err")"
    grep -qF -- "maskbake info: warning: $T/$1.gltf: mesh 0 primitive 0: $2" "$T/err" ||
        fail "$1.gltf: the warning lacks '$2': $(cat "$T/err")"
}
check_warning uv_ubyte "TEXCOORD_0 (accessor 2) has componentType 5121 (unsigned byte), but glTF allows float, or normalized unsigned byte or short"
check_warning normal_short "NORMAL (accessor 1) has componentType 5122 (normalized short), but glTF allows float"
check_warning position_short "POSITION (accessor 0) has componentType 5122 (short), but glTF allows float"
check_warning position_no_minmax "POSITION (accessor 0) has no min and max"
check_warning stride_small "NORMAL (accessor 1): its bufferView 1 has byteStride 4, smaller than its element (12 bytes)"
check_warning uv_ubyte_twice "TEXCOORD_0 (accessor 2) has componentType 5121"
grep -qF "(and at 1 more place)" "$T/err" || fail "the second primitive is not counted: $(cat "$T/err")"
check_warning index_stride "indices (accessor 3): its bufferView 3 has byteStride 4, which glTF forbids on an index view"
check_warning minmax_wrong "POSITION (accessor 0) declares min (0, 0, 0) and max (1, 1, 0.5), but its data spans (0, 0, 0) to (1, 1, 0)"
check_any_warning() { # FILE TEXT: info says one warning, holding TEXT (after the file name)
    expect 0 "$MASKBAKE" info "$T/$1.gltf"
    [ "$(wc -l <"$T/err")" -eq 1 ] || fail "$1.gltf: not one warning line: $(cat "$T/err")"
    grep -qF -- "maskbake info: warning: $T/$1.gltf: $2" "$T/err" || fail "$1.gltf: the warning lacks '$2': $(cat "$T/err")"
}
check_any_warning type_offset_string "accessor 2: byteOffset is a string, but glTF requires an integer: it reads as 0"
check_any_warning type_name_number "node 0: name is an integer, but glTF requires a string: it reads as no name (no part)"
check_any_warning type_offset_float "accessor 2: byteOffset is a fractional number, but glTF requires an integer: it reads as 0"
check_any_warning type_material_string "mesh 0 primitive 0: material is a string, but glTF requires an integer: it reads as absent"

one_line_error 3 "$T/material_missing.gltf: mesh 0 primitive 0: material 3 does not exist" \
    "$MASKBAKE" info "$T/material_missing.gltf"
one_line_error 3 "$T/indices_float.gltf: mesh 0 primitive 0: indices have componentType 5126" \
    "$MASKBAKE" info "$T/indices_float.gltf"
one_line_error 3 "$T/indices_five.gltf: mesh 0 primitive 0: a TRIANGLES primitive of 5 indices, not a multiple of 3" \
    "$MASKBAKE" info "$T/indices_five.gltf"

# bake: the warning on the log as "warning: FILE: ...", and in report.json's input_warnings.
expect 0 "$MASKBAKE" bake --low "$T/uv_ubyte.gltf" --high "$T/valid.gltf" --out "$T/b1" --size 16 --samples 4 \
    --outputs mask
grep -qF "maskbake bake: warning: $T/uv_ubyte.gltf: mesh 0 primitive 0: TEXCOORD_0 (accessor 2)" "$T/err" ||
    fail "bake: no warning about the low poly: $(cat "$T/err")"
mb_input_warning "$T/b1/report.json" "$T/uv_ubyte.gltf: mesh 0 primitive 0: TEXCOORD_0 (accessor 2)" ||
    fail "report.json's input_warnings"
expect 0 "$MASKBAKE" bake --low "$T/valid.gltf" --high "$T/position_no_minmax.gltf" --out "$T/b2" --size 16 \
    --samples 4 --outputs mask
grep -qF "maskbake bake: warning: $T/position_no_minmax.gltf: mesh 0 primitive 0: POSITION (accessor 0) has no min and max" \
    "$T/err" || fail "bake: no warning about the high poly: $(cat "$T/err")"
expect 0 "$MASKBAKE" bake --low "$T/valid.gltf" --high "$T/valid.gltf" --out "$T/b3" --size 16 --samples 4 --outputs mask
! grep -q "warning" "$T/err" || fail "bake of valid files warned: $(cat "$T/err")"
python3 -c 'import json,sys; assert json.load(open(sys.argv[1]))["input_warnings"] == []' "$T/b3/report.json" ||
    fail "report.json lists warnings for valid inputs"
# batch: the shared high poly's warning once on the batch's stderr.
echo '{"low": "valid.gltf", "high": "position_no_minmax.gltf", "out": "bj", "size": 16, "samples": 4, "outputs": ["mask"]}' \
    >"$T/job.json"
echo '{"jobs": ["job.json"]}' >"$T/manifest.json"
expect 0 "$MASKBAKE" batch "$T/manifest.json" --summary "$T/batch.json"
[ "$(grep -c "maskbake batch: warning: $T/position_no_minmax.gltf: mesh 0 primitive 0: POSITION (accessor 0) has no min" \
    "$T/err")" -eq 1 ] || fail "batch: the high poly's warning not said once: $(cat "$T/err")"
echo "cli_gltf_schema: ok"
