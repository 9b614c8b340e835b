#!/usr/bin/env bash
# cli_derived.sh - derived channels end to end, through jobs and flags, against exact answers:
# the two-materials plane (metal x < 0: metallic 1, roughness 0.25, base colour G 0.6; paint
# x > 0: 0, 0.75, 0.4; low poly z < 0: metallic 0.3, roughness 0.6; z > 0: 0.8, 0.1) and the
# painted plane (vertex colour R = 1 inside a disc around (0.2, -0.1)). Both are flat, so AO is
# 1, cavity 0, curvature 0.5, the normal (0.5, 0.5, 1) and the filtered smoothness the base.
# 16-bit undithered: a value v is the code round(v * 65535). UV: u = (x + 1) / 2, v = (z + 1) / 2
# with v down the image, so at 32 x 32 texel (4, 16) lies at x < 0 and (27, 16) at x > 0,
# (16, 4) at z < 0 and (16, 27) at z > 0.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_derived
mb_job_fixtures

# at FILE X Y WANT : texel (X, Y) of FILE holds exactly WANT (codes, space-separated).
at() {
    local got
    got=$(mb_pixel "$1" "$2" "$3")
    [ "$got" = "$4" ] || fail "$(basename "$(dirname "$1")")/$(basename "$1") at ($2, $3): $got, expected $4"
}

# Every mask-map channel derived (metallic and smoothness from the high poly's materials, AO,
# cavity), and the ORM, normal and detail maps from the same sources.
expect 0 "$MASKBAKE" bake --job "$J/derived.json" --out "$T/d" --quiet --threads 1
at "$T/d/mask.png" 4 16 "65535 65535 0 49151"   # metal: R 1, G AO 1, B cavity 0, A min(0.8, 1 - 0.25)
at "$T/d/mask.png" 27 16 "0 65535 0 16384"      # paint: A min(0.8, 1 - 0.75)
at "$T/d/orm.png" 4 16 "65535 16384 65535"      # R AO, G 1 - A, B metallic
at "$T/d/orm.png" 27 16 "65535 49151 0"
at "$T/d/normal.png" 4 16 "32768 32768 65535"   # flat: (0.5, 0.5, 1)
at "$T/d/normal.png" 27 16 "32768 32768 65535"
at "$T/d/detail.png" 4 16 "39321 32768 32768 32768"  # R base colour G, G normal Y, B remap(curvature), A normal X
at "$T/d/detail.png" 27 16 "26214 32768 32768 32768"
python3 - "$T/d/model.gltf" <<'PY' || fail "the derived glTF"
import json, sys
g = json.load(open(sys.argv[1]))
m = g["materials"][0]
uris = [i["uri"] for i in g["images"]]
assert uris[m["occlusionTexture"]["index"]] == "orm.png", (m, uris)
assert m["pbrMetallicRoughness"]["metallicRoughnessTexture"]["index"] == m["occlusionTexture"]["index"]
assert uris[m["normalTexture"]["index"]] == "normal.png", (m, uris)
assert m["extras"]["hdrp_mask_map"] == "mask.png"
assert all(a in g["meshes"][0]["primitives"][0]["attributes"] for a in ("NORMAL", "TANGENT", "TEXCOORD_0"))
PY
# The exported glTF, its normal map included, passes the Khronos validator where installed.
mb_validate_gltf "$T/d/model.gltf"
# Same bits on 2 threads and another tile size.
expect 0 "$MASKBAKE" bake --job "$J/derived.json" --out "$T/d2" --quiet --threads 2 --tile-size 7
for f in mask.png orm.png normal.png detail.png; do
    cmp "$T/d/$f" "$T/d2/$f" || fail "$f differs between 1 and 2 threads"
done

# The low poly's own materials: no high poly read.
expect 0 "$MASKBAKE" bake --job "$J/low-material.json" --out "$T/l" --quiet
at "$T/l/mask.png" 16 4 "19661 65535 0 26214"   # z < 0: metallic 0.3, A 1 - 0.6
at "$T/l/mask.png" 16 27 "52428 65535 0 58982"  # z > 0: metallic 0.8, A 1 - 0.1
at "$T/l/orm.png" 16 27 "65535 6554 52428"
python3 - "$T/l/model.gltf" <<'PY' || fail "low-material glTF"
import json, sys
m = json.load(open(sys.argv[1]))["materials"][0]
assert "metallicRoughnessTexture" in m["pbrMetallicRoughness"] and "normalTexture" not in m, m
PY

# A painted vertex-colour mask lands in B where it was painted, and nowhere else.
expect 0 "$MASKBAKE" bake --job "$J/vertex-color.json" --out "$T/v" --quiet
at "$T/v/mask.png" 19 14 "0 65535 65535 32768"  # inside the disc
at "$T/v/mask.png" 2 2 "0 65535 0 32768"        # far outside it

# The issue's example on the command line: flags instead of a job, an 8-bit detail map.
M=(--low "$J/materials/low.glb" --high "$J/materials/high.glb" --size 32 --samples 8 --quiet)
expect 0 "$MASKBAKE" bake "${M[@]}" --out "$T/f" --depth 16 --no-dither --metallic material.metallic \
    --smoothness "min(normal-variance, invert(material.roughness))" --detail-mask "remap(ao, 0, 0.5)" \
    --outputs mask,detail
at "$T/f/mask.png" 4 16 "65535 65535 65535 49151"  # no base given: 1 - roughness 0.25, so min = 0.75
at "$T/f/mask.png" 27 16 "0 65535 65535 16384"
[ ! -e "$T/f/orm.png" ] && [ ! -e "$T/f/model.gltf" ] && [ -s "$T/f/detail.png" ] || fail "--outputs mask,detail: $(ls "$T/f")"
# --layout adds one built-in map to the list: the HDRP detail map next to the defaults.
expect 0 "$MASKBAKE" bake "${M[@]}" --out "$T/k" --metallic 0 --layout hdrp-detail
for f in mask.png orm.png normal.png detail.png model.gltf; do [ -s "$T/k/$f" ] || fail "--layout hdrp-detail: no $f"; done
expect 2 "$MASKBAKE" bake "${M[@]}" --out "$T/k2" --layout hdrp-nope
# DirectX and OpenGL agree on a flat normal; the report says which was used.
expect 0 "$MASKBAKE" bake --job "$J/normal.json" --out "$T/n" --quiet --depth 16 --no-dither
at "$T/n/normal.png" 10 10 "32768 32768 65535"
python3 -c "import json,sys; o=json.load(open(sys.argv[1]))['options']; assert o['normal_convention']=='directx', o" \
    "$T/n/report.json" || fail "normal convention not reported"
# A detail map from a normal-map image: its X in A, its Y in G.
oiiotool --pattern constant:color=0.25,0.75,1 32x32 3 -d uint16 -o "$T/detail_n.png"
expect 0 "$MASKBAKE" bake "${M[@]}" --out "$T/g" --depth 16 --no-dither --ao 1 --metallic 0 \
    --detail-normal "$T/detail_n.png" --detail-albedo 0.5 --detail-smoothness 0.5 --outputs detail
at "$T/g/detail.png" 4 16 "32768 49151 32768 16384"
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['passes']==[], r['passes']" "$T/g/report.json" ||
    fail "an all-image detail map ran passes"

# A signal whose input the high poly lacks: exit 3 naming it.
expect 3 "$MASKBAKE" bake --low "$J/painted/low.obj" --high "$J/painted/high.ply" --size 16 --quiet --out "$T/x" \
    --metallic material.metallic --outputs mask
grep -q "painted/high.ply" "$T/err" || fail "the mesh without materials is not named: $(cat "$T/err")"

mb_finish
echo "cli_derived: ok"
