#!/usr/bin/env bash
# cli_textures.sh - the high poly's textures through the CLI: an OBJ high poly whose map_Pr
# (-imfchan g) holds roughness 64/255 bakes smoothness code 191 into the mask map with
# --smoothness "invert(material.roughness)"; a map_Pr file that is missing is exit 3 with one
# line naming it and the material, and a bake that reads no material signal does not open it.
# A glTF occlusionTexture is listed by `info` and bakes as `material.occlusion`, alone or times AO.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_textures

quad() { # FILE [MTL]: the unit square (normal +z), UVs = x, y
    { [ -z "${2:-}" ] || printf 'mtllib %s\n' "$2"
      printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n'
      [ -z "${2:-}" ] || printf 'usemtl scan\n'
      printf 'f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n'; } >"$1"
}
quad "$T/low.obj"
quad "$T/high.obj" high.mtl
printf 'newmtl scan\nmap_Pr -imfchan g rough.png\n' >"$T/high.mtl"
expect 0 "$MASKBAKE" pack --layout gltf-orm --r 1 --g 0.25 --b 0 --size 4x4 -o "$T/rough.png"
B=(--low "$T/low.obj" --high "$T/high.obj" --size 8 --samples 4 --metallic 0 --outputs mask --no-dither --quiet)

expect 0 "$MASKBAKE" bake "${B[@]}" --out "$T/baked" --smoothness "invert(material.roughness)"
a=$(mb_pixel "$T/baked/mask.png" 4 4 | awk '{print $4}')
[ "$a" = 191 ] || fail "smoothness code $a, expected 191 (1 - 64/255)"

rm "$T/rough.png"
one_line_error 3 "rough.png" "$MASKBAKE" bake "${B[@]}" --out "$T/missing" --smoothness "invert(material.roughness)"
grep -qF "material 'scan'" "$T/err" || fail "the error does not name the material: $(cat "$T/err")"
expect 0 "$MASKBAKE" bake "${B[@]}" --out "$T/factors" --smoothness 0.5

# glTF occlusionTexture (R code 128, strength 0.25): `info` lists it; as the AO source it bakes
# 1 + 0.25 (128/255 - 1) = 0.8755 (code 223) with no AO ray, and multiplied into the baked AO of the
# open quad (1) the same.
expect 0 "$MASKBAKE" pack --layout gltf-orm --r 0.502 --g 0 --b 0 --size 4x4 -o "$T/ao.png"
python3 - "$T/ao.gltf" <<'PY'
import base64, json, struct, sys
pos = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
uv = struct.pack("<8f", 0, 1, 1, 1, 1, 0, 0, 0)
idx = struct.pack("<6H", 0, 1, 2, 0, 2, 3)
data = base64.b64encode(pos + uv + idx).decode()
g = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
     "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
     "materials": [{"name": "scan", "occlusionTexture": {"index": 0, "strength": 0.25}}],
     "textures": [{"source": 0}], "images": [{"uri": "ao.png"}],
     "buffers": [{"byteLength": 92, "uri": "data:application/octet-stream;base64," + data}],
     "bufferViews": [{"buffer": 0, "byteLength": 80}, {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
     "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                    "min": [0, 0, 0], "max": [1, 1, 0]},
                   {"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC2"},
                   {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]}
json.dump(g, open(sys.argv[1], "w"))
PY
"$MASKBAKE" info "$T/ao.gltf" >"$T/info.txt" || fail "info ao.gltf exited $?"
grep -q "texture occlusion .*TEXCOORD_0 .*ao.png  (found)" "$T/info.txt" || fail "no occlusion line: $(cat "$T/info.txt")"
O=(--low "$T/low.obj" --high "$T/ao.gltf" --size 8 --samples 4 --metallic 0 --smoothness 0.5 --outputs mask --no-dither)
expect 0 "$MASKBAKE" bake "${O[@]}" --out "$T/occlusion" --ao material.occlusion
g=$(mb_pixel "$T/occlusion/mask.png" 4 4 | awk '{print $2}')
[ "$g" = 223 ] || fail "AO from the occlusion texture: code $g, expected 223"
python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['rays']; sys.exit(r['ao'] != 0)" "$T/occlusion/report.json" ||
    fail "the occlusion texture as AO traced AO rays"
expect 0 "$MASKBAKE" bake "${O[@]}" --out "$T/combined" --ao "mul(ao, material.occlusion)"
g=$(mb_pixel "$T/combined/mask.png" 4 4 | awk '{print $2}')
[ "$g" = 223 ] || fail "baked AO times the occlusion texture: code $g, expected 223"
python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['rays']; sys.exit(r['ao'] == 0)" "$T/combined/report.json" ||
    fail "mul(ao, material.occlusion) traced no AO ray"
mb_finish
