#!/usr/bin/env bash
# cli_info.sh - `maskbake info`: text and --json output on hand-written meshes, exit codes.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch mesh-cli-info

# A quad with a UV seam-free layout, plus a triangle whose UV island overlaps the quad's.
cat > "$T/low.obj" <<'OBJ'
v 0 0 0
v 2 0 0
v 2 1 0
v 0 1 -0.5
v 3 0 0
v 4 0 0
v 3 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0 0
vt 0.5 0
vt 0 0.5
f 1/1 2/2 3/3 4/4
f 5/5 6/6 7/7
OBJ

json="$T/low.json"
"$MASKBAKE" info --json "$T/low.obj" > "$json" || fail "info --json exited $?"
python3 - "$json" "$T/low.obj" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
def check(cond, what):
    if not cond:
        sys.exit("FAIL: %s (got %s)" % (what, json.dumps(d)))
keys = ["triangles", "vertices", "has_uv", "has_normals", "has_colors", "has_materials", "bbox_min",
        "bbox_max", "bbox_diagonal", "uv_min", "uv_max", "uv_overlap_fraction", "degenerate_triangles",
        "degenerate_uv_triangles", "boundary_edges", "nonmanifold_edges", "nonmanifold_faces",
        "polygons_split", "materials", "file"]
for k in keys:
    check(k in d, "key %s" % k)
check(d["file"] == sys.argv[2], "file")
check(d["triangles"] == 3, "triangles")
check(d["vertices"] == 7, "vertices")
check(d["polygons_split"] == 1, "polygons_split")
check(d["has_uv"] is True and d["has_normals"] is False and d["has_colors"] is False, "attribute flags")
check(d["has_materials"] is False and d["materials"] == [], "materials")
check(d["bbox_min"] == [0, 0, -0.5] and d["bbox_max"] == [4, 1, 0], "bbox")
check(abs(d["bbox_diagonal"] - (16 + 1 + 0.25) ** 0.5) < 1e-12, "diagonal")
# OBJ v is flipped: v' = 1 - v, so [0, 1] stays [0, 1]
check(d["uv_min"] == [0, 0] and d["uv_max"] == [1, 1], "uv bounds")
check(d["boundary_edges"] == 4 + 3 and d["nonmanifold_edges"] == 0 and d["nonmanifold_faces"] == 0, "edges")
check(d["degenerate_triangles"] == 0 and d["degenerate_uv_triangles"] == 0, "degenerate")
f = d["uv_overlap_fraction"]
# The mesh has UVs, so the fraction is computed (null would be a lost check, not a pass): the
# small triangle (area 1/8) lies inside the quad's UV square: overlap ~ 1/8 of coverage 1.
check(f is not None and 0.08 < f < 0.17, "uv overlap fraction")
PY

# Non-manifold, degenerate and colours through an ASCII PLY.
cat > "$T/high.ply" <<'PLY'
ply
format ascii 1.0
element vertex 6
property float x
property float y
property float z
property uchar red
property uchar green
property uchar blue
element face 4
property list uchar int vertex_indices
end_header
0 0 0 255 0 0
1 0 0 0 255 0
0.5 1 0 0 0 255
0.5 -1 0 9 9 9
0.5 0 1 9 9 9
2 2 2 9 9 9
3 0 1 2
3 1 0 3
3 0 1 4
3 5 5 5
PLY
"$MASKBAKE" info --json "$T/high.ply" > "$json" 2> "$T/stderr.txt" || fail "info high.ply exited $?"
[ ! -s "$T/stderr.txt" ] || fail "info printed on stderr: $(cat "$T/stderr.txt")"
python3 - "$json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
ok = (d["triangles"] == 4 and d["nonmanifold_faces"] == 1 and d["nonmanifold_edges"] == 1
      and d["degenerate_triangles"] == 1 and d["has_colors"] is True and d["has_uv"] is False
      and d["uv_min"] is None and d["uv_overlap_fraction"] is None)
if not ok:
    sys.exit("FAIL: high.ply facts: %s" % json.dumps(d))
PY

# Text output names the facts.
out=$("$MASKBAKE" info "$T/low.obj") || fail "info text exited $?"
grep -q "^triangles: *3$" <<<"$out" || fail "text output lacks the triangle count: $out"
grep -q "polygons split: *1" <<<"$out" || fail "text output lacks polygons split: $out"

# A flat-shaded cube (one normal per face): info names the high-poly load (8 vertices, not 24);
# the quad above has no normals: no such line, and null in JSON.
cat > "$T/flat.obj" <<'OBJ'
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
vn 0 0 -1
vn 0 0 1
vn 0 -1 0
vn 0 1 0
vn -1 0 0
vn 1 0 0
f 1//1 4//1 3//1 2//1
f 5//2 6//2 7//2 8//2
f 1//3 2//3 6//3 5//3
f 4//4 8//4 7//4 3//4
f 1//5 5//5 8//5 4//5
f 2//6 3//6 7//6 6//6
OBJ
"$MASKBAKE" info "$T/flat.obj" > "$T/flat.txt" || fail "info flat.obj exited $?"
grep -q "^vertices: *24$" "$T/flat.txt" || fail "flat cube as written: $(cat "$T/flat.txt")"
grep -q "^flat-shaded: .* loads with 8 vertices$" "$T/flat.txt" || fail "no flat-shaded line: $(cat "$T/flat.txt")"
"$MASKBAKE" info --json "$T/flat.obj" | python3 -c "import json,sys; assert json.load(sys.stdin)['flat_shaded_high_vertices'] == 8"
"$MASKBAKE" info "$T/low.obj" | grep -q "flat-shaded" && fail "flat-shaded line for a mesh without normals"
"$MASKBAKE" info --json "$T/low.obj" | python3 -c "import json,sys; assert json.load(sys.stdin)['flat_shaded_high_vertices'] is None"

# Textures per material: an OBJ whose material reads map_Kd (present), map_Pr and map_Pm from one
# image (present) and a norm (missing), and a glTF with a normalTexture in a data: URI.
printf 'P3\n1 1\n255\n0 0 0\n' > "$T/kd.ppm"
cp "$T/kd.ppm" "$T/pbr.ppm"
cat > "$T/tex.mtl" <<'MTL'
newmtl painted
map_Kd kd.ppm
map_Pr -imfchan g pbr.ppm
map_Pm -imfchan g pbr.ppm
norm -bm 0.5 gone.png
MTL
cat > "$T/tex.obj" <<'OBJ'
mtllib tex.mtl
v 0 0 0
v 1 0 0
v 0 1 0
vt 0 0
vt 1 0
vt 0 1
usemtl painted
f 1/1 2/2 3/3
OBJ
"$MASKBAKE" info "$T/tex.obj" > "$T/tex.txt" || fail "info tex.obj exited $?"
grep -q "texture base_color .*TEXCOORD_0 .*kd.ppm  (found)" "$T/tex.txt" || fail "no base colour line: $(cat "$T/tex.txt")"
grep -q "texture metallic_roughness .*pbr.ppm  (found)" "$T/tex.txt" || fail "no metallic-roughness line: $(cat "$T/tex.txt")"
grep -q "texture normal .*gone.png  (missing)" "$T/tex.txt" || fail "no missing normal map line: $(cat "$T/tex.txt")"
"$MASKBAKE" info --json "$T/tex.obj" > "$json" || fail "info --json tex.obj exited $?"
python3 - "$json" "$T" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
t = {x["slot"]: x for x in d["materials"][0]["textures"]}
ok = (sorted(t) == ["base_color", "metallic_roughness", "normal"]
      and t["base_color"]["file"] == sys.argv[2] + "/kd.ppm" and t["base_color"]["found"] is True
      and t["normal"]["found"] is False and t["normal"]["texcoord"] == 0 and t["normal"]["embedded"] is False)
if not ok:
    sys.exit("FAIL: OBJ textures: %s" % json.dumps(d["materials"]))
PY
python3 - "$T/tex.gltf" <<'PY'
import base64, json, struct, sys
pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
uv = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
data = base64.b64encode(pos + uv).decode()
png = base64.b64encode(b"\x89PNG\r\n\x1a\n").decode()
g = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
     "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
     "materials": [{"name": "scan", "normalTexture": {"index": 0, "texCoord": 0}}],
     "textures": [{"source": 0}], "images": [{"uri": "data:image/png;base64," + png}],
     "buffers": [{"byteLength": 60, "uri": "data:application/octet-stream;base64," + data}],
     "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
     "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                    "min": [0, 0, 0], "max": [1, 1, 0]},
                   {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}]}
json.dump(g, open(sys.argv[1], "w"))
PY
"$MASKBAKE" info --json "$T/tex.gltf" > "$json" || fail "info --json tex.gltf exited $?"
python3 - "$json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
t = d["materials"][0]["textures"]
ok = (len(t) == 1 and t[0]["slot"] == "normal" and t[0]["embedded"] is True and t[0]["found"] is True
      and t[0]["file"].endswith("tex.gltf#image0.png"))
if not ok:
    sys.exit("FAIL: glTF data-URI normal map: %s" % json.dumps(d["materials"]))
PY

# --help documents every flag and exits 0.
help=$("$MASKBAKE" info --help) || fail "--help exited $?"
for flag in --json --help; do grep -q -- "$flag" <<<"$help" || fail "--help does not document $flag"; done

# Exit codes: 3 for a missing or invalid file (message names it), 2 for usage errors.
expect 3 "$MASKBAKE" info "$T/missing.obj"
grep -q "missing.obj" "$T/err" || fail "missing file message does not name the file"
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nend_header\n' > "$T/cut.ply"
expect 3 "$MASKBAKE" info "$T/cut.ply"
grep -q "cut.ply" "$T/err" || fail "truncated file message does not name the file"
for args in "--bogus $T/low.obj" "" "$T/low.obj $T/low.obj" "--json=1 $T/low.obj"; do
    # shellcheck disable=SC2086
    expect 2 "$MASKBAKE" info $args
done
echo "cli_info: ok"
