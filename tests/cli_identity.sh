#!/usr/bin/env bash
# cli_identity.sh - a bake's identity (maskbake/output.h) covers every byte it reads. For each
# kind of file a bake reads (a glTF low poly, its .bin and its image, a PLY high poly and its
# TextureFile, a GLB cage, a channel source's image, an OBJ low poly, its .mtl and the .mtl's
# map), `bake --skip-unchanged` bakes again after one byte of that file changed, and again after
# the byte changed back with the file's size and mtime those of the stamped state (touch -r); it
# skips when nothing changed. A batch's cache follows the same identity: a changed .bin rebakes
# the job, which reports no "cached"; a changed .mtl Pm rebakes --metallic low-material.metallic.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_identity

D="$MB_SOURCE_DIR/fixtures/demo"
Q=(--size 16x16 --samples 1 --tile-size 16 --seed 1 --max-miss 1)

# --- The inputs. A low poly as glTF: a bake's own model.gltf with its model.bin and images.
expect 0 "$MASKBAKE" bake --low "$D/low.obj" --high "$D/high.ply" "${Q[@]}" --metallic 0 --quiet --out "$T/src"
I="$T/in"
mkdir "$I"
cp "$T/src/model.gltf" "$T/src/model.bin" "$I/"
python3 - "$I/model.gltf" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
assert g.get("images"), "the exported glTF names no image"
for i, image in enumerate(g["images"]):
    image["uri"] = "tex%d.png" % i
    open(sys.argv[1].rsplit("/", 1)[0] + "/tex%d.png" % i, "wb").write(b"not read by the bake %d\n" % i)
json.dump(g, open(sys.argv[1], "w"))
PY
# A PLY high poly naming its texture in a comment.
python3 - "$D/high.ply" "$I/high.ply" <<'PY'
import sys
data = open(sys.argv[1], "rb").read()
first = data.index(b"\n") + 1
second = data.index(b"\n", first) + 1
open(sys.argv[2], "wb").write(data[:second] + b"comment TextureFile high_tex.png\n" + data[second:])
PY
echo "the high poly's texture" > "$I/high_tex.png"
# A GLB cage: the glTF low poly's geometry in its BIN chunk.
python3 - "$I/model.gltf" "$I/model.bin" "$I/cage.glb" <<'PY'
import json, struct, sys
g = json.load(open(sys.argv[1]))
binary = open(sys.argv[2], "rb").read()
g["buffers"] = [{"byteLength": len(binary)}]
text = json.dumps(g).encode()
text += b" " * (-len(text) % 4)
binary += b"\0" * (-len(binary) % 4)
body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(binary), b"BIN\0") + binary
open(sys.argv[3], "wb").write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
PY
# A channel source's image: a 4x4 PGM, raw bytes, so any byte of it is a pixel.
python3 -c 'import sys; open(sys.argv[1], "wb").write(b"P5\n4 4\n255\n" + bytes(range(0, 160, 10)))' "$I/detail.pgm"
# An OBJ low poly with a material library: Pm read through --metallic low-material.metallic.
{ echo "mtllib low.mtl"; echo "usemtl painted"; grep -v '^mtllib\|^usemtl' "$D/low.obj"; } > "$I/low.obj"
printf 'newmtl painted\nPm 0.25\nmap_Kd low_kd.png\n' > "$I/low.mtl"
echo "the low poly's base colour" > "$I/low_kd.png"

GLTF=(bake --low "$I/model.gltf" --high "$I/high.ply" --cage "$I/cage.glb" --detail-mask "$I/detail.pgm"
      "${Q[@]}" --metallic 0 --out "$T/g" --skip-unchanged)
OBJ=(bake --low "$I/low.obj" --high "$I/high.ply" "${Q[@]}" --metallic low-material.metallic --out "$T/o"
     --skip-unchanged)

# The offset of a byte whose lowest bit may flip with the file still valid, by kind.
offset_of() { # KIND FILE
    python3 - "$1" "$2" <<'PY'
import json, sys
kind, path = sys.argv[1:]
data = open(path, "rb").read()
def accessor_at(g, attribute):
    a = g["accessors"][g["meshes"][0]["primitives"][0]["attributes"][attribute]]
    return g["bufferViews"][a["bufferView"]].get("byteOffset", 0) + a.get("byteOffset", 0)
if kind in ("gltf", "glb"): # a letter of the asset's generator string (a GLB's JSON chunk)
    print(data.index(b'"generator"') + len(b'"generator"') + 3)
elif kind == "bin":     # the least significant byte of the first UV's u
    print(accessor_at(json.load(open(path[:-len("model.bin")] + "model.gltf")), "TEXCOORD_0"))
elif kind == "ply":     # the least significant byte of the first vertex's x
    print(data.index(b"end_header\n") + len(b"end_header\n"))
elif kind == "obj":     # the last digit of the first vertex line
    v = data.index(b"\nv ") + 1
    print(data.index(b"\n", v) - 1)
elif kind == "mtl":     # Pm 0.25 -> 0.35
    print(data.index(b"Pm 0.") + 5)
else:                   # anywhere: a file the bake only hashes, or a pixel
    print(len(data) - 2)
PY
}

flip() { # FILE OFFSET: the lowest bit of one byte, the size unchanged
    python3 -c '
import sys
path, at = sys.argv[1], int(sys.argv[2])
data = bytearray(open(path, "rb").read())
data[at] ^= 1
open(path, "wb").write(data)' "$1" "$2"
}

baked() { # WHAT CMD...: the run bakes (no "up to date")
    expect 0 "$MASKBAKE" "${@:2}"
    ! grep -q "up to date" "$T/out" || fail "$1: the bake was skipped as up to date"
    grep -q "texels covered" "$T/out" || fail "$1: no bake ran: $(cat "$T/out")"
}
skipped() { # WHAT CMD...
    expect 0 "$MASKBAKE" "${@:2}"
    grep -q "up to date" "$T/out" || fail "$1: nothing changed, yet it baked: $(cat "$T/out")"
}

baked "first glTF bake" "${GLTF[@]}"
skipped "glTF rerun" "${GLTF[@]}"
baked "first OBJ bake" "${OBJ[@]}"
skipped "OBJ rerun" "${OBJ[@]}"

check_kind() { # KIND FILE CONFIG-NAME
    local kind=$1 file=$2 name=$3
    local -n cmd=$name
    local at
    at=$(offset_of "$kind" "$file")
    echo "cli_identity: $kind ($(basename "$file"), byte $at)"
    flip "$file" "$at"
    baked "$kind: one byte of $(basename "$file") changed" "${cmd[@]}"
    touch -r "$file" "$T/stamped-mtime"
    flip "$file" "$at" # back: the same size, and the mtime of the state just stamped
    touch -r "$T/stamped-mtime" "$file"
    baked "$kind: $(basename "$file") changed, same size and mtime" "${cmd[@]}"
    skipped "$kind: nothing changed after $(basename "$file")" "${cmd[@]}"
}
check_kind gltf "$I/model.gltf" GLTF
check_kind bin "$I/model.bin" GLTF
check_kind image "$I/tex0.png" GLTF
check_kind ply "$I/high.ply" GLTF
check_kind texture "$I/high_tex.png" GLTF
check_kind glb "$I/cage.glb" GLTF
check_kind pixel "$I/detail.pgm" GLTF
check_kind obj "$I/low.obj" OBJ
check_kind mtl "$I/low.mtl" OBJ
check_kind map "$I/low_kd.png" OBJ

# The .mtl's Pm is the metallic channel's source: changing it changes the maps it bakes.
cp "$T/o/mask.png" "$T/mask-pm25.png"
sed -i 's/^Pm 0.25/Pm 0.75/' "$I/low.mtl"
baked "Pm 0.75" "${OBJ[@]}"
! cmp -s "$T/o/mask.png" "$T/mask-pm25.png" || fail "Pm 0.75 baked the mask map of Pm 0.25"

# --- A batch's cache: a job over the glTF low poly is cached until only its .bin changes.
mkdir "$T/batch"
cat > "$T/batch/job.json" <<JSON
{"low": "$I/model.gltf", "high": "$I/high.ply", "out": "$T/batch/out", "size": "16x16", "samples": 1,
 "tile_size": 16, "seed": 1, "max_miss": 1, "channels": {"metallic": 0}}
JSON
echo '{"jobs": ["job.json"]}' > "$T/batch/manifest.json"
status() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["jobs"][0]["status"])' "$T/batch/batch.json"; }
expect 0 "$MASKBAKE" batch "$T/batch/manifest.json"
[ "$(status)" = ok ] || fail "batch: first run $(status)"
expect 0 "$MASKBAKE" batch "$T/batch/manifest.json"
[ "$(status)" = cached ] || fail "batch: rerun $(status)"
flip "$I/model.bin" "$(offset_of bin "$I/model.bin")"
cp "$T/batch/out/mask.png" "$T/batch-mask-before.png"
expect 0 "$MASKBAKE" batch "$T/batch/manifest.json"
[ "$(status)" = ok ] || fail "batch: a changed .bin (its UVs) left the job $(status)"

# The stamp names every file it covers: the .bin and the images the glTF references.
python3 - "$T/g/stamp.json" <<'PY' || fail "stamp.json does not list the referenced files"
import json, sys
s = json.load(open(sys.argv[1]))
files = {f["path"].rsplit("/", 1)[1]: f for f in s["files"]}
for name in ("model.gltf", "model.bin", "tex0.png", "high.ply", "high_tex.png", "cage.glb", "detail.pgm"):
    assert name in files, (name, sorted(files))
assert files["model.bin"]["referenced"] and files["model.bin"]["role"] == "low", files["model.bin"]
assert files["high_tex.png"]["role"] == "high" and files["detail.pgm"]["role"] == "image"
assert len(s["build"]) == 16 and len(s["stamp"]) == 16
PY
mb_finish
echo "cli_identity: ok"
