#!/usr/bin/env bash
# cli_permat.sh - `maskbake bake --per-material`: one texture set per low-poly material, each
# the bits a `--material` bake of that material alone gives, files named by a safe stem of the
# material's name, one glTF keeping every material with its own maps, per-material counts in
# report.json, and the overwrite guard over the new names. Every input is generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-permat
mb_fixture well # high.ply: a well, so AO varies over its floor
HIGH="$W/high.ply"

# The well's floor (y = -1, |x|, |z| <= 0.7) cut into three strips, each its own material laid
# over the whole UV square (as FlightHelmet's materials are), plus a material no primitive uses.
# Names: a space, a slash, and two that sanitise alike ("a/b" and "A_b" -> a_b, case ignored).
python3 - "$T" <<'PY'
import base64, json, struct, sys
T = sys.argv[1]
xs = [-0.7, -0.25, 0.2, 0.7]
pos, uv, idx = b"", b"", b""
for s in range(3):
    x0, x1 = xs[s], xs[s + 1]
    pos += struct.pack("<12f", x0, -1, -0.7, x1, -1, -0.7, x1, -1, 0.7, x0, -1, 0.7)
    uv += struct.pack("<8f", 0, 0, 1, 0, 1, 1, 0, 1)
    b = 4 * s
    idx += struct.pack("<6H", b, b + 2, b + 1, b, b + 3, b + 2)
blob = pos + uv + idx
prims = [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2 + s, "material": s} for s in range(3)]
acc = [{"bufferView": 0, "componentType": 5126, "count": 12, "type": "VEC3", "min": [-0.7, -1, -0.7], "max": [0.7, -1, 0.7]},
       {"bufferView": 1, "componentType": 5126, "count": 12, "type": "VEC2"}]
acc += [{"bufferView": 2, "byteOffset": 12 * s, "componentType": 5123, "count": 6, "type": "SCALAR"} for s in range(3)]
doc = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
       "materials": [{"name": "left side"}, {"name": "a/b"}, {"name": "A_b"}, {"name": "unused"}],
       "meshes": [{"primitives": prims}], "accessors": acc,
       "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 144}, {"buffer": 0, "byteOffset": 144, "byteLength": 96},
                       {"buffer": 0, "byteOffset": 240, "byteLength": 36}],
       "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}]}
open(T + "/strips.gltf", "w").write(json.dumps(doc))

# The same floor as an OBJ of two materials that share the vertices of their common edge, a
# ridge at x = 0, each with the whole UV square and no normals of its own: the welded normals
# at the ridge are per material (each strip's own), as a bake of one material alone sees them.
obj = ["mtllib strips.mtl"]
for x, y in ((-0.7, -1), (0, -0.9), (0.7, -1)):
    obj += ["v %g %g -0.7" % (x, y), "v %g %g 0.7" % (x, y)]
obj += ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
obj += ["usemtl metal", "f 1/1 2/4 4/3", "f 1/1 4/3 3/2",
        "usemtl paint", "f 3/1 4/4 6/3", "f 3/1 6/3 5/2"]
open(T + "/strips.obj", "w").write("\n".join(obj) + "\n")
open(T + "/strips.mtl", "w").write("newmtl metal\nKd 0.8 0.8 0.8\nnewmtl paint\nKd 0.2 0.4 0.8\n")
PY

COMMON=(--high "$HIGH" --size 48 --samples 16 --metallic 0 --channels-exr)

# --- glTF low poly: one set per material with triangles; "unused" is skipped with a note.
expect 0 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/pm" "${COMMON[@]}" --per-material
grep -q "^maskbake bake: 3 materials of 48x48, " "$T/out" || fail "summary: $(cat "$T/out")"
grep -q "no maps for the materials without triangles: 3 'unused'" "$T/err" || fail "no skip note: $(cat "$T/err")"
! grep -q "covered by more than one triangle" "$T/err" || fail "per-material still warns of overlap: $(cat "$T/err")"
stems=(left_side a_b_1 A_b_2)
for s in "${stems[@]}"; do
    for f in mask_$s.png orm_$s.png normal_$s.png ao_$s.exr coverage_$s.exr miss_$s.exr; do
        [ -f "$T/pm/$f" ] || fail "missing $f: $(ls "$T/pm")"
    done
done
[ ! -e "$T/pm/mask.png" ] && [ ! -e "$T/pm/mask_unused.png" ] || fail "unexpected files: $(ls "$T/pm")"

# Each set holds exactly its material's texels: the bits of a --material bake of it alone.
for m in 0 1 2; do
    s=${stems[$m]}
    expect 0 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/one$m" "${COMMON[@]}" --material "$m"
    for f in mask orm normal; do
        cmp -s "$T/one$m/$f.png" "$T/pm/${f}_$s.png" || fail "material $m: ${f}_$s.png differs from --material $m"
    done
    for f in ao coverage miss; do
        cmp -s "$T/one$m/$f.exr" "$T/pm/${f}_$s.exr" || fail "material $m: ${f}_$s.exr differs from --material $m"
    done
done
# The strips are not alike (the AO falls towards the well's wall), so the comparison has teeth.
! cmp -s "$T/pm/mask_left_side.png" "$T/pm/mask_a_b_1.png" || fail "two materials baked the same maps"

# report.json: every output once, and per material its texels, coverage, misses, overlap and files.
python3 - "$T/pm" "$T" <<'PY'
import json, sys
d, T = sys.argv[1], sys.argv[2]
r = json.load(open(d + "/report.json"))
stems = ["left_side", "a_b_1", "A_b_2"]
names = ["left side", "a/b", "A_b"]
want = []
for s in stems:
    want += ["%s/%s_%s.%s" % (d, b, s, e) for b, e in (("mask", "png"), ("orm", "png"), ("normal", "png"), ("ao", "exr"),
                                                       ("coverage", "exr"), ("miss", "exr"))]
want += [d + "/model.gltf", d + "/model.bin", d + "/report.json"]
if sorted(r["outputs"]) != sorted(want) or r["outputs"][-1] != d + "/report.json":
    sys.exit("FAIL: outputs %s" % r["outputs"])
mats = r["materials"]
if [m["index"] for m in mats] != [0, 1, 2] or [m["name"] for m in mats] != names:
    sys.exit("FAIL: materials %s" % mats)
total = 0
for k, m in enumerate(mats):
    one = json.load(open("%s/one%d/report.json" % (T, k)))
    for key in ("texels", "covered_texels", "miss_texels", "overlap_texels"):
        if m[key] != one[key]:
            sys.exit("FAIL: material %d %s %s != --material's %s" % (k, key, m[key], one[key]))
    if m["covered_texels"] != 48 * 48 or abs(m["coverage"] - 1) > 1e-12 or m["overlap_texels"] != 0:
        sys.exit("FAIL: material %d should cover its whole square once: %s" % (k, m))
    if len(m["outputs"]) != 6 or not all(stems[k] in p for p in m["outputs"]):
        sys.exit("FAIL: material %d files %s" % (k, m["outputs"]))
    total += m["covered_texels"]
if r["covered_texels"] != total or r["texels"] != 3 * 48 * 48:
    sys.exit("FAIL: totals %s %s" % (r["covered_texels"], r["texels"]))
if not any("unused" in n for n in r["notes"]):
    sys.exit("FAIL: notes %s" % r["notes"])
PY

# The glTF keeps the three materials (names as in the file), one primitive each, each pointing
# at its own ORM and normal maps and naming its own mask map.
check_gltf() {
    python3 - "$1" "$2" <<'PY'
import json, struct, sys
path, texcoord = sys.argv[1], int(sys.argv[2])
if path.endswith(".glb"):
    b = open(path, "rb").read()
    n, = struct.unpack("<I", b[12:16])
    d = json.loads(b[20:20 + n])
else:
    d = json.load(open(path))
stems = {"left side": "left_side", "a/b": "a_b_1", "A_b": "A_b_2"}
mats = d["materials"]
if sorted(m["name"] for m in mats) != sorted(stems) or len(d["meshes"][0]["primitives"]) != 3:
    sys.exit("FAIL: %s materials %s" % (path, [m["name"] for m in mats]))
if sorted(p["material"] for p in d["meshes"][0]["primitives"]) != [0, 1, 2]:
    sys.exit("FAIL: %s primitives %s" % (path, d["meshes"][0]["primitives"]))
uri = lambda t: d["images"][d["textures"][t["index"]]["source"]]["uri"]
for m in mats:
    s = stems[m["name"]]
    got = (uri(m["occlusionTexture"]), uri(m["pbrMetallicRoughness"]["metallicRoughnessTexture"]),
           uri(m["normalTexture"]), m["extras"]["hdrp_mask_map"])
    if got != ("orm_%s.png" % s, "orm_%s.png" % s, "normal_%s.png" % s, "mask_%s.png" % s):
        sys.exit("FAIL: %s material %s points at %s" % (path, m["name"], got))
    for t in (m["occlusionTexture"], m["pbrMetallicRoughness"]["metallicRoughnessTexture"], m["normalTexture"]):
        if t.get("texCoord", 0) != texcoord:
            sys.exit("FAIL: %s texCoord %s" % (path, t))
PY
}
check_gltf "$T/pm/model.gltf" 0
mb_validate_gltf "$T/pm/model.gltf"

# With a lightmap set (--uv-set 1) each material's textures say texCoord 1 and the file keeps
# TEXCOORD_0 as the low poly has it.
python3 - "$T" <<'PY'
import base64, json, struct, sys
T = sys.argv[1]
d = json.load(open(T + "/strips.gltf"))
blob = base64.b64decode(d["buffers"][0]["uri"].split(",", 1)[1])
uv1 = struct.pack("<24f", *[c * 0.5 for c in struct.unpack_from("<24f", blob, 144)])
d["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(uv1)})
d["accessors"].append({"bufferView": 3, "componentType": 5126, "count": 12, "type": "VEC2"})
for p in d["meshes"][0]["primitives"]:
    p["attributes"]["TEXCOORD_1"] = len(d["accessors"]) - 1
blob += uv1
d["buffers"][0] = {"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}
open(T + "/strips_uv1.gltf", "w").write(json.dumps(d))
PY
expect 0 "$MASKBAKE" bake --low "$T/strips_uv1.gltf" --out "$T/pm_uv1" "${COMMON[@]}" --per-material --uv-set 1
check_gltf "$T/pm_uv1/model.gltf" 1
grep -q '"TEXCOORD_0"' "$T/pm_uv1/model.gltf" || fail "--uv-set 1 lost TEXCOORD_0"
mb_validate_gltf "$T/pm_uv1/model.gltf"

# A re-bake into the same folder replaces its own files; GLB works alike.
expect 0 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/pm" "${COMMON[@]}" --per-material
expect 0 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/pmglb" "${COMMON[@]}" --per-material --glb
check_gltf "$T/pmglb/model.glb" 0
mb_validate_gltf "$T/pmglb/model.glb"
cmp -s "$T/pm/mask_a_b_1.png" "$T/pmglb/mask_a_b_1.png" || fail "--glb changed a map"

# --- OBJ low poly whose two materials share an edge: the maps and the exported frames (normals,
# tangents) of each material are those of its --material bake.
OBJ=(--ray-front 0.3 --ray-back 0.3)
expect 0 "$MASKBAKE" bake --low "$T/strips.obj" --out "$T/obj" "${COMMON[@]}" "${OBJ[@]}" --per-material
for m in metal paint; do
    expect 0 "$MASKBAKE" bake --low "$T/strips.obj" --out "$T/obj_$m" "${COMMON[@]}" "${OBJ[@]}" --material "$m"
    for f in mask orm normal; do
        cmp -s "$T/obj_$m/$f.png" "$T/obj/${f}_$m.png" || fail "OBJ $m: ${f}_$m.png differs from --material $m"
    done
done
python3 - "$T" <<'PY'
import os, sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.environ["MB_SOURCE_DIR"] + "/tests")
import gltf_accessors
T = sys.argv[1]
def corners(path, name):
    d, read = gltf_accessors.load(path)
    m = [i for i, x in enumerate(d["materials"]) if x["name"] == name][0]
    p = [p for p in d["meshes"][0]["primitives"] if p["material"] == m][0]
    at = {k: read(v) for k, v in p["attributes"].items()}
    return sorted(tuple(round(c, 5) for k in ("POSITION", "NORMAL", "TANGENT", "TEXCOORD_0") for c in at[k][i[0]])
                  for i in read(p["indices"]))
for m in ("metal", "paint"):
    got = corners(T + "/obj/model.gltf", m)
    if got != corners(T + "/obj_%s/model.gltf" % m, m):
        sys.exit("FAIL: the frames of %s differ from its --material export" % m)
    ridge = [c for c in got if abs(c[0]) < 1e-6]
    if not ridge or any(abs(c[4] - 1) < 1e-3 for c in ridge): # a whole-mesh weld would give (0, 1, 0)
        sys.exit("FAIL: %s's ridge normals %s are not its own strip's" % (m, ridge))
PY
mb_validate_gltf "$T/obj/model.gltf"

# --- Usage: --per-material excludes --material and --shard (exit 2), from flags or a job file.
expect 2 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/u1" "${COMMON[@]}" --per-material --material 0
grep -q -- "--per-material and --material exclude each other" "$T/err" || fail "usage: $(cat "$T/err")"
expect 2 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/u2" "${COMMON[@]}" --per-material --shard 1/2
grep -q -- "--per-material and --shard exclude each other" "$T/err" || fail "usage: $(cat "$T/err")"
[ ! -e "$T/u1" ] && [ ! -e "$T/u2" ] || fail "a usage error wrote a folder"
printf '{"low": "strips.gltf", "high": "%s", "out": "job_out", "size": 48, "samples": 16, "per_material": true, "channels": {"metallic": 0}}\n' \
    "$HIGH" >"$T/job.json"
expect 0 "$MASKBAKE" bake --job "$T/job.json" --channels-exr
cmp -s "$T/job_out/mask_A_b_2.png" "$T/pm/mask_A_b_2.png" || fail "the job key per_material bakes otherwise"
printf '{"low": "strips.gltf", "out": "job_out2", "per_material": true, "material": "a/b"}\n' >"$T/job2.json"
expect 2 "$MASKBAKE" bake --job "$T/job2.json"
# A batch job (one forked child, the high poly loaded by the batch) bakes the same sets.
printf '{"jobs": [{"low": "strips.gltf", "high": "%s", "out": "batch_out", "size": 48, "samples": 16, "per_material": true, "channels": {"metallic": 0}}]}\n' \
    "$HIGH" >"$T/manifest.json"
expect 0 "$MASKBAKE" batch "$T/manifest.json"
for s in left_side a_b_1 A_b_2; do
    cmp -s "$T/batch_out/normal_$s.png" "$T/pm/normal_$s.png" || fail "batch: normal_$s.png differs"
done
# A mesh without materials has nothing to split: exit 3.
"$MB_FIXTURES_BIN" plane "$T/plane" >/dev/null
expect 3 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/plane/high.ply" --out "$T/nomat" --per-material
grep -q "has no materials, so --per-material has nothing to split" "$T/err" || fail "no materials: $(cat "$T/err")"
# --max-miss holds for each set, and the failure names the material (a high poly elsewhere).
expect 1 "$MASKBAKE" bake --low "$T/strips.gltf" --high "$T/plane/high.ply" --out "$T/missed" --size 16 --per-material
grep -q "material 0 'left side': 100.0% of the 256 covered texels missed the high poly" "$T/err" ||
    fail "miss failure: $(cat "$T/err")"
[ -z "$(ls -A "$T/missed")" ] || fail "a failed bake left files: $(ls -A "$T/missed")"

# --- The guard over the new names: a file of a material's name that no bake wrote needs
# --force; a low poly whose glTF references a file of that name is never written over.
mkdir -p "$T/user"
echo mine >"$T/user/orm_left_side.png"
expect 4 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/user" "${COMMON[@]}" --per-material
grep -q "orm_left_side.png" "$T/err" || fail "guard message: $(cat "$T/err")"
[ "$(cat "$T/user/orm_left_side.png")" = mine ] || fail "the user's file was replaced"
[ ! -e "$T/user/mask_a_b_1.png" ] || fail "a refused bake wrote files"
expect 0 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/user" "${COMMON[@]}" --per-material --force
mkdir -p "$T/refs"
python3 - "$T" <<'PY'
import json, sys
T = sys.argv[1]
d = json.load(open(T + "/strips.gltf"))
d["images"] = [{"uri": "normal_a_b_1.png"}]
d["textures"] = [{"source": 0}]
d["materials"][1]["normalTexture"] = {"index": 0}
open(T + "/refs/strips.gltf", "w").write(json.dumps(d))
PY
echo theirs >"$T/refs/normal_a_b_1.png"
expect 2 "$MASKBAKE" bake --low "$T/refs/strips.gltf" --out "$T/refs" "${COMMON[@]}" --per-material --force
grep -q "normal_a_b_1.png" "$T/err" || fail "reference guard: $(cat "$T/err")"
[ "$(cat "$T/refs/normal_a_b_1.png")" = theirs ] || fail "a referenced file was replaced"

# --- Without --per-material the overlap warning names it as the fix.
expect 0 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/all" "${COMMON[@]}"
grep -q "bake one set of maps per material with --per-material, or one material with --material NAME|INDEX" \
    "$T/err" || fail "the overlap warning lacks --per-material: $(cat "$T/err")"

# --- The sheet and page are the run's: one of each, showing every set's maps.
expect 0 "$MASKBAKE" bake --low "$T/strips.gltf" --out "$T/looks" --high "$HIGH" --size 48 --samples 16 \
    --metallic 0 --per-material --report-html
for f in preview.png report.html mask_left_side.png mask_a_b_1.png mask_A_b_2.png; do
    [ -f "$T/looks/$f" ] || fail "--per-material --report-html: no $f"
done
for f in preview_left_side.png report_left_side.html; do
    [ ! -e "$T/looks/$f" ] || fail "--per-material --report-html: a per-set $f"
done
for stem in left_side a_b_1 A_b_2; do
    grep -q "mask_$stem.png" "$T/looks/report.html" || fail "report.html does not show mask_$stem.png"
done

echo "cli_permat: ok"
