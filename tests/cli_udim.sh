#!/usr/bin/env bash
# cli_udim.sh - `maskbake bake --udim`: a low poly whose UVs span UDIM tiles 1001, 1002, 1011 and
# 1012 bakes one set of maps per tile (mask.1001.png, ...), each the bits of a bake of that
# part alone with its UVs moved into [0, 1], for 1 and 2 threads alike; one glTF with a material
# and a primitive per tile whose UVs stay in their tiles, validated; report.json's and plan's
# tile lists; --per-material with --udim; the job key; a single-tile file without --udim bakes
# one mask.png as before; UVs outside 1001..1100 are exit 3. Every input is generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-udim
mb_fixture well # high.ply: a well, so AO varies over its floor (y = -1, radius 1)
HIGH="$W/high.ply"

# The floor's four quadrants (|x|, |z| <= 0.7), each a quad with the whole UV square of its own
# tile (OBJ v runs up, as UDIM counts): quad.obj holds all four, part_N.obj quadrant N alone in
# tile 1001, shifted_N.obj quadrant N alone in its tile. Two materials (a, b) alternate by
# quadrant. The UVs are dyadic, so a shift by a tile is exact.
python3 - "$T" <<'PY'
import sys
T = sys.argv[1]
quads = [(-0.7, 0, -0.7, 0, 1001, 0, 0), (0, 0.7, -0.7, 0, 1002, 1, 0),
         (-0.7, 0, 0, 0.7, 1011, 0, 1), (0, 0.7, 0, 0.7, 1012, 1, 1)]
def quad(x0, x1, z0, z1, du, dv, base, mtl):
    v = ["v %g -1 %g" % (x, z) for x, z in ((x0, z0), (x1, z0), (x1, z1), (x0, z1))]
    vt = ["vt %g %g" % (u + du, w + dv) for u, w in ((0, 0), (1, 0), (1, 1), (0, 1))]
    b = base
    f = ["usemtl %s" % mtl] if mtl else []
    f += ["f %d/%d %d/%d %d/%d" % (b + 1, b + 1, b + 3, b + 3, b + 2, b + 2),
          "f %d/%d %d/%d %d/%d" % (b + 1, b + 1, b + 4, b + 4, b + 3, b + 3)]
    return v, vt, f
def write(path, parts, mtl=False):
    v, vt, f = [], [], []
    for k, (x0, x1, z0, z1, tile, du, dv) in enumerate(parts):
        a, b, c = quad(x0, x1, z0, z1, du, dv, 4 * k, ("a" if tile % 2 else "b") if mtl else None)
        v += a; vt += b; f += c
    head = ["mtllib ab.mtl"] if mtl else []
    open(path, "w").write("\n".join(head + v + vt + f) + "\n")
write(T + "/quad.obj", quads)
write(T + "/quad_ab.obj", quads, mtl=True)
open(T + "/ab.mtl", "w").write("newmtl a\nKd 0.8 0.8 0.8\nnewmtl b\nKd 0.2 0.4 0.8\n")
for n, q in enumerate(quads):
    write("%s/part_%d.obj" % (T, q[4]), [q[:4] + (q[4], 0, 0)])
    write("%s/shifted_%d.obj" % (T, q[4]), [q])
# Outside the tiles: u at 10 and beyond, u below 0, v below 0.
for name, du, dv in (("u10", 10, 0), ("uneg", -1, 0), ("vneg", 0, -1), ("v10", 0, 10)):
    write("%s/bad_%s.obj" % (T, name), [quads[0][:4] + (0, du, dv)])
write(T + "/last.obj", [quads[0][:4] + (1100, 9, 9)])  # the last tile, u and v in [9, 10)
# A triangle of tile 1001 reaching over its edge into 1002: clipped at it and counted.
open(T + "/cross.obj", "w").write("v -0.7 -1 -0.7\nv 0.7 -1 -0.7\nv 0 -1 0.7\n"
                                  "vt 0 0\nvt 1.5 0\nvt 0 1\nf 1/1 2/2 3/3\n")
PY

TILES=(1001 1002 1011 1012)
COMMON=(--high "$HIGH" --size 32 --samples 16 --metallic 0 --channels-exr --seed 3)
MAPS=(mask.png orm.png normal.png ao.exr coverage.exr miss.exr)
# tiled NAME TILE : mask.png -> mask.1001.png
tiled() { echo "${1%.*}.$2.${1##*.}"; }

# --- four tiles: four sets of maps, nothing else.
expect 0 "$MASKBAKE" bake --low "$T/quad.obj" --out "$T/udim" "${COMMON[@]}" --udim --threads 2
grep -q "^maskbake bake: 4 tiles of 32x32, " "$T/out" || fail "summary: $(cat "$T/out")"
for t in "${TILES[@]}"; do
    for f in "${MAPS[@]}"; do
        [ -f "$T/udim/$(tiled "$f" "$t")" ] || fail "missing $(tiled "$f" "$t"): $(ls "$T/udim")"
    done
done
[ "$(ls "$T/udim" | grep -c '\.png$')" -eq 12 ] || fail "other maps than 3 per tile: $(ls "$T/udim")"
[ ! -e "$T/udim/mask.png" ] || fail "--udim wrote mask.png"

# Each tile is the bits of a bake of its quadrant alone with its UVs in [0, 1].
for t in "${TILES[@]}"; do
    expect 0 "$MASKBAKE" bake --low "$T/part_$t.obj" --out "$T/one$t" "${COMMON[@]}" --threads 2
    for f in "${MAPS[@]}"; do
        cmp -s "$T/one$t/$f" "$T/udim/$(tiled "$f" "$t")" ||
            fail "tile $t: $(tiled "$f" "$t") differs from the bake of part_$t.obj alone"
    done
done
# The quadrants see the well's wall from different sides, so the comparison has teeth.
! cmp -s "$T/udim/mask.1001.png" "$T/udim/mask.1002.png" || fail "two tiles baked the same mask map"
! cmp -s "$T/udim/mask.1001.png" "$T/udim/mask.1011.png" || fail "two tiles baked the same mask map"

# The same bits on one thread.
expect 0 "$MASKBAKE" bake --low "$T/quad.obj" --out "$T/udim1" "${COMMON[@]}" --udim --threads 1
for t in "${TILES[@]}"; do
    for f in "${MAPS[@]}"; do
        cmp -s "$T/udim/$(tiled "$f" "$t")" "$T/udim1/$(tiled "$f" "$t")" ||
            fail "$(tiled "$f" "$t") differs between 1 and 2 threads"
    done
done
cmp -s "$T/udim/model.bin" "$T/udim1/model.bin" || fail "model.bin differs between 1 and 2 threads"

# report.json: the tiles, each with its counts (those of its own bake) and files; the sums.
python3 - "$T" <<'PY'
import json, sys
T = sys.argv[1]
d = T + "/udim"
r = json.load(open(d + "/report.json"))
tiles = r.get("tiles")
if "materials" in r or not tiles or [t["udim"] for t in tiles] != [1001, 1002, 1011, 1012]:
    sys.exit("FAIL: tiles %s" % tiles)
total = 0
for t in tiles:
    one = json.load(open("%s/one%d/report.json" % (T, t["udim"])))
    for key in ("texels", "covered_texels", "miss_texels", "overlap_texels"):
        if t[key] != one[key]:
            sys.exit("FAIL: tile %d %s %s != its own bake's %s" % (t["udim"], key, t[key], one[key]))
    if "name" in t or "index" in t:
        sys.exit("FAIL: a tile of every material names one: %s" % t)
    want = sorted("%s/%s.%d.%s" % (d, b, t["udim"], e) for b, e in
                  (("mask", "png"), ("orm", "png"), ("normal", "png"), ("ao", "exr"), ("coverage", "exr"), ("miss", "exr")))
    if sorted(t["outputs"]) != want:
        sys.exit("FAIL: tile %d files %s" % (t["udim"], t["outputs"]))
    total += t["covered_texels"]
if r["covered_texels"] != total or r["texels"] != 4 * 32 * 32:
    sys.exit("FAIL: totals %s %s" % (r["covered_texels"], r["texels"]))
PY

# The glTF: one material and one primitive per tile, each pointing at its tile's maps, and the
# UVs as the low poly has them (each primitive's inside its own tile; glTF's v runs down, so
# tile 1011's v is in [-1, 0]): a REPEAT sampler reads each tile's texture.
check_gltf() {
    python3 - "$1" <<'PY'
import os, sys
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.environ["MB_SOURCE_DIR"] + "/tests")
import gltf_accessors
path = sys.argv[1]
d, read = gltf_accessors.load(path)
mats = d["materials"]
prims = d["meshes"][0]["primitives"]
if sorted(m["name"] for m in mats) != ["maskbake.%d" % t for t in (1001, 1002, 1011, 1012)] or len(prims) != 4:
    sys.exit("FAIL: materials %s, %d primitives" % ([m["name"] for m in mats], len(prims)))
if any(s.get("wrapS", 10497) != 10497 or s.get("wrapT", 10497) != 10497 for s in d["samplers"]):
    sys.exit("FAIL: samplers %s" % d["samplers"])
uri = lambda t: d["images"][d["textures"][t["index"]]["source"]]["uri"]
for p in prims:
    m = mats[p["material"]]
    tile = int(m["name"].split(".")[1])
    got = (uri(m["occlusionTexture"]), uri(m["pbrMetallicRoughness"]["metallicRoughnessTexture"]),
           uri(m["normalTexture"]), m["extras"]["hdrp_mask_map"])
    if got != ("orm.%d.png" % tile, "orm.%d.png" % tile, "normal.%d.png" % tile, "mask.%d.png" % tile):
        sys.exit("FAIL: material %s points at %s" % (m["name"], got))
    col, row = (tile - 1001) % 10, (tile - 1001) // 10
    uvs = read(p["attributes"]["TEXCOORD_0"])
    corners = [uvs[i[0]] for i in read(p["indices"])]
    if len(corners) != 6 or not all(col <= u <= col + 1 and -row <= v <= 1 - row for u, v in corners):
        sys.exit("FAIL: primitive of tile %d has UVs %s" % (tile, corners))
PY
}
check_gltf "$T/udim/model.gltf" || fail "glTF layout"
mb_validate_gltf "$T/udim/model.gltf"

# plan lists the tiles, in text and JSON; the job key does what the flag does.
expect 0 "$MASKBAKE" plan --low "$T/quad.obj" --high "$HIGH" --udim
grep -qx "udim tiles: 1001 1002 1011 1012 (one set of maps each: mask.1001.png, ...)" "$T/out" || fail "plan: $(cat "$T/out")"
expect 0 "$MASKBAKE" plan --low "$T/quad.obj" --high "$HIGH" --udim --json
cp "$T/out" "$T/plan.json"
# Each tile is a map of its own: the estimate is the sum of the parts' own plans.
for t in "${TILES[@]}"; do
    expect 0 "$MASKBAKE" plan --low "$T/part_$t.obj" --high "$HIGH" --json
    cp "$T/out" "$T/plan_$t.json"
done
python3 - "$T" "${TILES[@]}" <<'PY'
import json, sys
T, tiles = sys.argv[1], [int(t) for t in sys.argv[2:]]
p = json.load(open(T + "/plan.json"))
if p["tiles"] != tiles:
    sys.exit("FAIL: plan tiles %s" % p["tiles"])
parts = [json.load(open("%s/plan_%d.json" % (T, t))) for t in tiles]
if p["estimated_rays"] != sum(q["estimated_rays"] for q in parts) or p["estimated_rays"] == parts[0]["estimated_rays"]:
    sys.exit("FAIL: plan estimate %s, the parts' %s" % (p["estimated_rays"], [q["estimated_rays"] for q in parts]))
for k, pass_ in enumerate(p["passes"]):
    if pass_["estimated_rays"] != sum(q["passes"][k]["estimated_rays"] for q in parts):
        sys.exit("FAIL: plan pass %s" % pass_)
PY
printf '{"low": "quad.obj", "high": "%s", "udim": true, "size": 32, "samples": 16, "seed": 3,
 "channels_exr": true, "channels": {"metallic": 0}}\n' "$HIGH" >"$T/job.json"
expect 0 "$MASKBAKE" bake --job "$T/job.json" --out "$T/job"
for t in "${TILES[@]}"; do
    cmp -s "$T/job/mask.$t.png" "$T/udim/mask.$t.png" || fail "job key udim: mask.$t.png differs from --udim's"
done

# A batch job (the high poly loaded by the batch) bakes the same tiles.
printf '{"jobs": [{"low": "quad.obj", "high": "%s", "out": "batch_out", "udim": true, "size": 32, "samples": 16,
 "seed": 3, "channels": {"metallic": 0}}]}\n' "$HIGH" >"$T/manifest.json"
expect 0 "$MASKBAKE" batch "$T/manifest.json"
for t in "${TILES[@]}"; do
    cmp -s "$T/batch_out/normal.$t.png" "$T/udim/normal.$t.png" || fail "batch: normal.$t.png differs"
done

# --udim-name: the tile's part of the names; its default is what --udim writes without it.
expect 0 "$MASKBAKE" bake --low "$T/quad.obj" --out "$T/named" "${COMMON[@]}" --udim --udim-name '_u<U>_v<V>' --outputs mask,gltf
for uv in "1001 u1_v1" "1002 u2_v1" "1011 u1_v2" "1012 u2_v2"; do
    cmp -s "$T/named/mask_${uv#* }.png" "$T/udim/mask.${uv%% *}.png" || fail "--udim-name: mask_${uv#* }.png: $(ls "$T/named")"
    grep -q "\"mask_${uv#* }.png\"" "$T/named/model.gltf" || fail "--udim-name: the glTF lacks mask_${uv#* }.png"
done
expect 0 "$MASKBAKE" bake --low "$T/quad.obj" --out "$T/default_named" "${COMMON[@]}" --udim --udim-name '.<UDIM>'
[ "$(ls "$T/default_named")" = "$(ls "$T/udim")" ] && cmp -s "$T/default_named/model.gltf" "$T/udim/model.gltf" ||
    fail "--udim-name .<UDIM> (the default) names otherwise: $(ls "$T/default_named")"
one_line_error 2 "--udim-name: '_<U>' names no tile: give <UDIM>, or <U> and <V>" \
    "$MASKBAKE" bake --low "$T/quad.obj" --out "$T/x" "${COMMON[@]}" --udim --udim-name '_<U>'
one_line_error 2 "unknown token at '<udim>'" "$MASKBAKE" bake --low "$T/quad.obj" --out "$T/x" --udim --udim-name '.<udim>'
printf '{"low": "quad.obj", "out": "x", "udim": true, "udim_name": "/<UDIM>"}\n' >"$T/badname.json"
one_line_error 3 "badname.json: udim_name: '/<UDIM>': '/' is not a letter, digit" "$MASKBAKE" bake --job "$T/badname.json"

# --- --per-material with --udim: a set per material and tile (mask_a.1002.png), each the bits of
# a --material bake of that material with --udim; materials name their glTF materials.
expect 0 "$MASKBAKE" bake --low "$T/quad_ab.obj" --out "$T/pmu" "${COMMON[@]}" --udim --per-material
grep -q "^maskbake bake: 4 texture sets of 32x32, " "$T/out" || fail "summary: $(cat "$T/out")"
for s in a.1001 b.1002 a.1011 b.1012; do
    [ -f "$T/pmu/mask_$s.png" ] || fail "missing mask_$s.png: $(ls "$T/pmu")"
done
expect 0 "$MASKBAKE" bake --low "$T/quad_ab.obj" --out "$T/ma" "${COMMON[@]}" --udim --material a
[ "$(ls "$T/ma" | grep -c '^mask\.')" -eq 2 ] || fail "--material a --udim: $(ls "$T/ma")"
for t in 1001 1011; do
    cmp -s "$T/ma/mask.$t.png" "$T/pmu/mask_a.$t.png" || fail "mask_a.$t.png differs from --material a --udim"
    cmp -s "$T/ma/mask.$t.png" "$T/udim/mask.$t.png" || fail "--material a's mask.$t.png differs from the plain --udim"
done
python3 - "$T/pmu" <<'PY'
import json, sys
d = sys.argv[1]
r = json.load(open(d + "/report.json"))
got = [(t["udim"], t["index"], t["name"]) for t in r["tiles"]]
if got != [(1001, 0, "a"), (1011, 0, "a"), (1002, 1, "b"), (1012, 1, "b")]:
    sys.exit("FAIL: per-material tiles %s" % got)
names = sorted(m["name"] for m in json.load(open(d + "/model.gltf"))["materials"])
if names != ["a.1001", "a.1011", "b.1002", "b.1012"]:
    sys.exit("FAIL: glTF materials %s" % names)
PY
mb_validate_gltf "$T/pmu/model.gltf"

# --- a single-tile file sitting in tile 1002: without --udim it bakes one mask.png as before
# (--uv-wrap repeat, the default), the bits of its UVs in [0, 1]; with --udim, mask.1002.png.
expect 0 "$MASKBAKE" bake --low "$T/shifted_1002.obj" --out "$T/single" "${COMMON[@]}" --threads 2
[ -f "$T/single/mask.png" ] && ! ls "$T/single" | grep -q '\.1002\.' || fail "single tile: $(ls "$T/single")"
for f in "${MAPS[@]}"; do
    cmp -s "$T/single/$f" "$T/one1002/$f" || fail "a file in tile 1002 without --udim: $f differs"
done
expect 0 "$MASKBAKE" bake --low "$T/shifted_1002.obj" --out "$T/single_udim" "${COMMON[@]}" --udim
[ "$(ls "$T/single_udim" | grep -c '\.png$')" -eq 3 ] && cmp -s "$T/single_udim/mask.1002.png" "$T/one1002/mask.png" ||
    fail "--udim of a file in tile 1002: $(ls "$T/single_udim")"

# --- a triangle crossing a tile edge belongs to its centroid's tile and is clipped there.
expect 0 "$MASKBAKE" bake --low "$T/cross.obj" --out "$T/cross" "${COMMON[@]}" --udim
[ -f "$T/cross/mask.1001.png" ] && [ ! -e "$T/cross/mask.1002.png" ] || fail "crossing: $(ls "$T/cross")"
grep -q "tile 1001: 1 of 1 triangles reach outside the UV square" "$T/err" || fail "crossing: $(cat "$T/err")"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); sys.exit(0 if r["uv_clipped_triangles"]==1 else "FAIL: clipped %s" % r["uv_clipped_triangles"])' "$T/cross/report.json"

# --- UVs outside the tiles 1001..1100: exit 3, one line naming the file and the UVs; nothing written.
for case in "u10 u 10..11, v 0..1" "uneg u -1..0, v 0..1" "vneg u 0..1, v -1..0" "v10 u 0..1, v 10..11"; do
    b=${case%% *}
    one_line_error 3 "$T/bad_$b.obj: --udim: triangle 0's UV centroid" \
        "$MASKBAKE" bake --low "$T/bad_$b.obj" --out "$T/bad_$b" "${COMMON[@]}" --udim
    grep -qF "lies in no UDIM tile 1001..1100 (0 <= u < 10 and 0 <= v < 10); the UVs span ${case#* }" "$T/err" ||
        fail "bad UVs: $(cat "$T/err")"
    [ ! -e "$T/bad_$b" ] || fail "a refused bake left $T/bad_$b"
    one_line_error 3 "$T/bad_$b.obj: --udim:" "$MASKBAKE" plan --low "$T/bad_$b.obj" --udim
done

expect 0 "$MASKBAKE" bake --low "$T/last.obj" --out "$T/last" "${COMMON[@]}" --udim --outputs mask
[ "$(ls "$T/last" | grep '\.png$')" = mask.1100.png ] || fail "tile 1100: $(ls "$T/last")"

# --- what --udim excludes: usage errors.
one_line_error 2 "--udim and --uv-wrap clip exclude each other" \
    "$MASKBAKE" bake --low "$T/quad.obj" --out "$T/x" "${COMMON[@]}" --udim --uv-wrap clip
one_line_error 2 "--udim and --shard exclude each other" \
    "$MASKBAKE" bake --low "$T/quad.obj" --out "$T/x" "${COMMON[@]}" --udim --shard 1/2
exit 0
