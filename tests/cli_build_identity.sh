#!/usr/bin/env bash
# cli_build_identity.sh - the build's part of a bake's identity (output/identity.c) is what
# runs: the program headers and loaded segments of the binary holding libmaskbake and of the
# OpenImageIO module. A changed byte in either's loaded code or data (a rebuilt binary) is
# another build: --skip-unchanged rebakes, with another "build" in stamp.json. A changed byte
# in a debug section, which never runs, is the same build: up to date.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-build-identity
mb_fixture well
cd "$T"
module="$(dirname "$MASKBAKE")/libmaskbake-oiio.so"
[ -f "$module" ] || { echo "no OpenImageIO module beside $MASKBAKE"; exit 77; }
mkdir bin
cp "$MASKBAKE" bin/maskbake # the executable's folder is where the module is looked for first
cp "$module" bin/libmaskbake-oiio.so
BAKE=(bin/maskbake bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --samples 2 --metallic 0 --out o
      --skip-unchanged --progress none)
build() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["build"])' o/stamp.json; }

# patch FILE WHERE : changes one byte of FILE in place: WHERE "loaded" a letter of a message
# string (loaded data), "debug" a byte in the middle of .debug_str; exit 3 when there is none.
patch() {
    python3 - "$1" "$2" <<'PY'
import struct, sys
path, where = sys.argv[1], sys.argv[2]
data = bytearray(open(path, "rb").read())
if where == "loaded":
    for needle in (b"usage: maskbake batch MANIFEST", b"cannot read image"):
        at = data.find(needle)
        if at >= 0:
            break
    else:
        sys.exit(2)
    data[at + len(needle) - 1] ^= 0x20  # a letter's case
else:
    shoff, = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x3A)
    sect = lambda i: struct.unpack_from("<IIQQQQ", data, shoff + i * shentsize)
    names = sect(shstrndx)[4]
    for i in range(shnum):
        name, _, _, _, off, size = sect(i)
        if data[names + name:data.index(b"\0", names + name)] == b".debug_str" and size > 2:
            data[off + size // 2] ^= 0x01
            break
    else:
        sys.exit(3)
open(path, "wb").write(data)
PY
}

expect 0 "${BAKE[@]}"
first=$(build)
expect 0 "${BAKE[@]}"
grep -q "is up to date" "$T/out" || fail "the same build did not skip: $(cat "$T/out")"

rc=0
patch bin/maskbake debug || rc=$?
if [ "$rc" -eq 3 ]; then
    mb_skip_part "the binary has no .debug_str (a build without debug information)"
else
    [ "$rc" -eq 0 ] || fail "could not patch the binary's debug section"
    expect 0 "${BAKE[@]}"
    grep -q "is up to date" "$T/out" || fail "a changed debug section counted as another build: $(cat "$T/out")"
fi

for file in bin/maskbake bin/libmaskbake-oiio.so; do
    before=$(build)
    patch "$file" loaded || fail "$file: no message string to change"
    expect 0 "${BAKE[@]}"
    ! grep -q "is up to date" "$T/out" || fail "$file: a changed loaded byte did not rebake"
    [ "$(build)" != "$before" ] || fail "$file: a changed loaded byte kept the build $before"
    expect 0 "${BAKE[@]}"
    grep -q "is up to date" "$T/out" || fail "$file: the rebuilt build did not skip next time"
done
[ "$(build)" != "$first" ] || fail "the build did not change"
echo "cli_build_identity: ok"
