#!/usr/bin/env bash
# cli_guard.sh - `maskbake bake` never writes over an input or a file an input references
# (glTF/GLB buffers and images, OBJ mtllib files and their texture maps), and replaces existing
# files only when an earlier bake wrote them (listed in report.json, unchanged since) or with
# --force. Every refused case checks that the user's files are byte-identical afterwards.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_guard

mb_fixture well
LOW="$W/low.obj"
HIGH="$W/high.ply"
Q=(--size 16 --samples 4 --quiet)

# sums DIR : one line per file of DIR (recursively) with its checksum, for before/after checks.
sums() { (cd "$1" && find . -type f -o -type l | sort | xargs cksum); }

# refused CODE DIR WHAT CMD... : CMD exits CODE with a one-line error that names WHAT, and the
# files of DIR are byte-identical afterwards.
refused() {
    local code=$1 dir=$2 what=$3
    shift 3
    local before
    before=$(sums "$dir")
    expect "$code" "$@"
    [ "$(wc -l < "$T/err")" -eq 1 ] || fail "error is not one line: $(cat "$T/err")"
    grep -qF -- "$what" "$T/err" || fail "error does not name $what: $(cat "$T/err")"
    [ "$(sums "$dir")" = "$before" ] || fail "files in $dir changed: $*"
}

# A low poly as glTF with an external model.bin, made by a bake; its images are then renamed.
expect 0 "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/src"

# --- glTF: buffers and images named like maskbake's outputs (model.bin, orm.png, mask.png).
mkdir "$T/duck"
cp "$T/src/model.bin" "$T/duck/model.bin"
head -c 300 /dev/urandom > "$T/duck/orm.png"
head -c 300 /dev/urandom > "$T/duck/mask.png"
python3 - "$T/src/model.gltf" "$T/duck/duck.gltf" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
# mask.png percent-encoded, plus a data: URI that names no file.
g["images"] = [{"uri": "orm.png"}, {"uri": "m%61sk.png"},
               {"uri": "data:image/png;base64,iVBORw0KGgo=", "name": "inline"}]
g["textures"] = [{"source": 0}, {"source": 1}]
json.dump(g, open(sys.argv[2], "w"))
PY
refused 2 "$T/duck" "duck.gltf" "$MASKBAKE" bake --low "$T/duck/duck.gltf" --high "$HIGH" "${Q[@]}" --out "$T/duck"
grep -q "mask.png" "$T/err" || fail "the colliding image is not named: $(cat "$T/err")"
# --force lifts only the "not written by maskbake" rule, never this one.
refused 2 "$T/duck" "duck.gltf" "$MASKBAKE" bake --low "$T/duck/duck.gltf" --high "$HIGH" "${Q[@]}" --out "$T/duck" --force
# Through a symlinked output directory and a relative --out.
ln -s "$T/duck" "$T/ducklink"
refused 2 "$T/duck" "duck.gltf" "$MASKBAKE" bake --low "$T/duck/duck.gltf" --high "$HIGH" "${Q[@]}" --out "$T/ducklink"
(cd "$T/duck" && refused 2 "$T/duck" "duck.gltf" "$MASKBAKE" bake --low duck.gltf --high "$HIGH" "${Q[@]}" --out .)
# A referenced file that does not exist yet is protected as well: writing it would change
# what the user's glTF shows.
rm "$T/duck/orm.png" "$T/duck/mask.png"
refused 2 "$T/duck" "mask.png" "$MASKBAKE" bake --low "$T/duck/duck.gltf" --high "$HIGH" "${Q[@]}" --out "$T/duck" --force
# The glTF itself still loads afterwards (its model.bin is intact), and bakes elsewhere.
expect 0 "$MASKBAKE" info "$T/duck/duck.gltf"
expect 0 "$MASKBAKE" bake --low "$T/duck/duck.gltf" --high "$HIGH" "${Q[@]}" --out "$T/duck-out"
# ... also when it is the high poly, not the low.
refused 2 "$T/duck" "duck.gltf" "$MASKBAKE" bake --low "$LOW" --high "$T/duck/duck.gltf" "${Q[@]}" --out "$T/duck"

# Buffers alone: a glTF without images whose buffer is model.bin (refused once mask.png and
# orm.png are past).
mkdir "$T/bin"
cp "$T/src/model.bin" "$T/bin/model.bin"
python3 - "$T/src/model.gltf" "$T/bin/duck.gltf" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
for k in ("images", "textures", "samplers", "materials"):
    g.pop(k, None)
for m in g["meshes"]:
    for p in m["primitives"]:
        p.pop("material", None)
json.dump(g, open(sys.argv[2], "w"))
PY
refused 2 "$T/bin" "model.bin" "$MASKBAKE" bake --low "$T/bin/duck.gltf" --high "$HIGH" "${Q[@]}" --out "$T/bin" --force
[ ! -e "$T/bin/mask.png" ] || fail "a refused bake wrote mask.png"

# --- GLB: the JSON chunk's external image orm.png; the geometry sits in the BIN chunk.
mkdir "$T/glb"
head -c 300 /dev/urandom > "$T/glb/orm.png"
python3 - "$T/src/model.gltf" "$T/src/model.bin" "$T/glb/duck.glb" <<'PY'
import json, struct, sys
g = json.load(open(sys.argv[1]))
binary = open(sys.argv[2], "rb").read()
g["buffers"] = [{"byteLength": len(binary)}]
g["images"] = [{"uri": "orm.png"}]
g["textures"] = [{"source": 0}, {"source": 0}]  # the normal texture's image is gone: a valid index
text = json.dumps(g).encode()
text += b" " * (-len(text) % 4)
binary += b"\0" * (-len(binary) % 4)
body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(binary), b"BIN\0") + binary
open(sys.argv[3], "wb").write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
PY
expect 0 "$MASKBAKE" info "$T/glb/duck.glb"
refused 2 "$T/glb" "duck.glb" "$MASKBAKE" bake --low "$T/glb/duck.glb" --high "$HIGH" "${Q[@]}" --out "$T/glb" --glb
# A truncated GLB's references cannot be listed: invalid input, nothing written.
head -c 40 "$T/glb/duck.glb" > "$T/glb/cut.glb"
refused 3 "$T/glb" "cut.glb" "$MASKBAKE" bake --low "$T/glb/cut.glb" --high "$HIGH" "${Q[@]}" --out "$T/glb-cut"
[ ! -e "$T/glb-cut" ] || fail "a refused bake created its output directory"

# --- OBJ: an mtllib whose texture maps (with options) are named like the outputs.
mkdir "$T/obj"
{ echo "mtllib duck.mtl"; cat "$LOW"; } > "$T/obj/duck.obj"
printf 'newmtl m\nKd 1 1 1\nmap_Kd -o 0 0 0 -s 1 1 1 -bm 0.5 orm.png\nmap_bump -bm 1 mask.png\n' > "$T/obj/duck.mtl"
head -c 300 /dev/urandom > "$T/obj/orm.png"
head -c 300 /dev/urandom > "$T/obj/mask.png"
refused 2 "$T/obj" "duck.mtl" "$MASKBAKE" bake --low "$T/obj/duck.obj" --high "$HIGH" "${Q[@]}" --out "$T/obj" --force
grep -q "duck.obj" "$T/err" || fail "the referencing OBJ is not named: $(cat "$T/err")"
# Only mask.png collides when orm.png's map is gone (the second map statement is read too).
sed -i '/map_Kd/d' "$T/obj/duck.mtl"
rm "$T/obj/orm.png"
refused 2 "$T/obj" "mask.png" "$MASKBAKE" bake --low "$T/obj/duck.obj" --high "$HIGH" "${Q[@]}" --out "$T/obj" --force
# The .mtl file itself, when it bears an output's name (report.json).
mkdir "$T/obj2"
{ echo "mtllib report.json"; cat "$LOW"; } > "$T/obj2/duck.obj"
printf 'newmtl m\nKd 1 1 1\n' > "$T/obj2/report.json"
refused 2 "$T/obj2" "report.json" "$MASKBAKE" bake --low "$T/obj2/duck.obj" --high "$HIGH" "${Q[@]}" --out "$T/obj2" --force
# An mtllib deep in a big OBJ is found too: after 3 MiB, and straddling the scan's 1 MiB chunks
# (the chunks without "mtllib" are skipped whole, so the line cut by a chunk edge must not be).
for at in straddle deep; do
    python3 - "$LOW" "$T/obj2/big-$at.obj" "$at" <<'PY'
import sys
low = open(sys.argv[1], "rb").read()
line = b"mtllib report.json\n"
target = (1 << 20) - 3 if sys.argv[3] == "straddle" else 3 << 20
comment = b"# " + b"x" * 37 + b"\n"
n = (target - len(low)) // len(comment) - 1
rest = target - len(low) - n * len(comment)
data = low + comment * n + b"#" * (rest - 1) + b"\n" + line
assert data.index(line) == target, (data.index(line), target)
open(sys.argv[2], "wb").write(data)
PY
    refused 2 "$T/obj2" "report.json" "$MASKBAKE" bake --low "$T/obj2/big-$at.obj" --high "$HIGH" "${Q[@]}" --out "$T/obj2" --force
done

# --- PLY: MeshLab names its texture in the header (`comment TextureFile orm.png`).
mkdir "$T/ply"
python3 - "$HIGH" "$T/ply/scan.ply" <<'PY'
import sys
data = open(sys.argv[1], "rb").read()
first = data.index(b"\n", data.index(b"\n") + 1) + 1  # after "ply" and "format ..."
open(sys.argv[2], "wb").write(data[:first] + b"comment TextureFile orm.png\n" + data[first:])
PY
head -c 300 /dev/urandom > "$T/ply/orm.png"
refused 2 "$T/ply" "scan.ply" "$MASKBAKE" bake --low "$LOW" --high "$T/ply/scan.ply" "${Q[@]}" --out "$T/ply" --force
grep -q "orm.png" "$T/err" || fail "the PLY's texture is not named: $(cat "$T/err")"

# --- Re-baking into the same folder is normal: no --force needed.
expect 0 "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/again"
expect 0 "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/again" --samples 8 --channels-exr
python3 - "$T/again/report.json" <<'PY'
import json, sys
assert json.load(open(sys.argv[1]))["options"]["samples"] == 8, "the re-bake did not replace report.json"
PY
# A file only touched still holds the bytes maskbake recorded: still maskbake's.
touch -d '+1 minute' "$T/again/orm.png"
expect 0 "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/again"
# ... but an output whose bytes changed since that bake is the user's now, whatever its mtime.
printf 'edited' >> "$T/again/orm.png"
touch -d '-1 day' "$T/again/orm.png"
refused 4 "$T/again" "orm.png" "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/again"
grep -q -- "--force" "$T/err" || fail "the refusal does not mention --force: $(cat "$T/err")"
expect 0 "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/again" --force

# --- A folder holding an unrelated mask.png needs --force, and then it is replaced.
mkdir "$T/foreign"
head -c 300 /dev/urandom > "$T/foreign/mask.png"
refused 4 "$T/foreign" "mask.png" "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/foreign"
[ ! -e "$T/foreign/report.json" ] || fail "a refused bake wrote report.json"
expect 0 "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/foreign" --force
oiiotool --info "$T/foreign/mask.png" >/dev/null || fail "--force did not replace mask.png with a PNG"
# A report.json that is not maskbake's does not vouch for anything (and is itself protected).
mkdir "$T/other"
echo '{"outputs": ["mask.png", "report.json"]}' > "$T/other/report.json"
refused 4 "$T/other" "report.json" "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/other"
# Files maskbake does not write are left alone and need no --force.
mkdir "$T/mixed"
echo "notes" > "$T/mixed/readme.txt"
expect 0 "$MASKBAKE" bake --low "$LOW" --high "$HIGH" "${Q[@]}" --out "$T/mixed"
[ "$(cat "$T/mixed/readme.txt")" = notes ] || fail "an unrelated file was touched"

# --- The inputs are read once before the load: the guard's one scan serves every output (the
# preview sheet and the report page, whose replacement rule differs, included) and hashes each
# OBJ for the stamp, so an OBJ high poly is opened twice in all: that scan and the load.
if strace -f -o /dev/null true 2>/dev/null; then
    mkdir "$T/once"
    cp "$LOW" "$T/once/high.obj"
    # LeakSanitizer cannot run under ptrace (a sanitizer build aborts): leaks are checked in
    # every other run.
    expect 0 env ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" strace -f -e trace=openat \
        -o "$T/once.strace" "$MASKBAKE" bake --low "$LOW" --high "$T/once/high.obj" "${Q[@]}" --out "$T/once/out" \
        --preview --report-html
    opens=$(grep -c 'once/high\.obj"' "$T/once.strace")
    [ "$opens" -eq 2 ] || fail "the high poly was opened $opens times, expected 2 (the guard's scan and the load)"
    # The stamp so taken is the one a --skip-unchanged run computes by reading the file itself:
    # that run bakes nothing (report.json untouched).
    report=$(cksum <"$T/once/out/report.json")
    expect 0 "$MASKBAKE" bake --low "$LOW" --high "$T/once/high.obj" "${Q[@]}" --out "$T/once/out" --preview \
        --report-html --skip-unchanged
    [ "$(cksum <"$T/once/out/report.json")" = "$report" ] ||
        fail "the stamp taken from the guard's read does not match a fresh one (the bake ran again)"
else
    mb_skip_part "cli_guard: the high poly's read count: strace cannot trace here"
fi

expect 0 "$MASKBAKE" bake --help
grep -q -- "--force" "$T/out" || fail "--help lacks --force"
echo "cli_guard: ok"
