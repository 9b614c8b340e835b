#!/usr/bin/env bash
# install_package.sh - the installed library package, used the way another program uses it:
#   - `cmake --install` into a temporary prefix (outside the build tree) gives libmaskbake.so
#     with its soname, maskbake.h, the CMake package, maskbake.pc, the executable and the OIIO
#     module in <libdir>/maskbake;
#   - libmaskbake.so exports exactly the functions the public headers declare (maskbake.h and
#     maskbake/*.h, each of which compiles on its own);
#   - docs/examples/bake.c builds against that tree with pkg-config and with a small CMake
#     project (find_package(maskbake), maskbake::maskbake), and both binaries bake the well
#     fixture: the mask map's G (AO) is the CLI's for the same settings within one 8-bit step
#     (dither) and not all open, and the OIIO module they load is the installed one, found
#     relative to libmaskbake.so (not to the executable, which lies elsewhere);
#   - docs/examples/bake_job.c (the job API, maskbake/job.h: one call) bakes into a folder the
#     mask, ORM and normal maps, model.gltf + model.bin and report.json, all in the folder's
#     record, the mask map's AO the CLI's within one 8-bit step; its notes come through its log
#     callback in the library's own spellings (job keys, not flags); a file maskbake did not
#     write in the way is exit 4, left as it was, and the error says "set force".
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}" "${MB_BUILD_DIR:?}" "${MB_FIXTURES_BIN:?}" "${CMAKE_COMMAND:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch install_package
outside=$(mktemp -d "${TMPDIR:-/tmp}/mb_install.XXXXXX")
trap 'rc=$?; rm -rf "$outside"; mb_cleanup $rc' EXIT
P="$outside/prefix"
"$CMAKE_COMMAND" --install "$MB_BUILD_DIR" --prefix "$P" >"$T/install.log" || fail "cmake --install failed"
lib=$(find "$P" -name 'libmaskbake.so.*.*.*' -type f)
[ -n "$lib" ] || fail "no libmaskbake.so.X.Y.Z under $P"
libdir=$(dirname "$lib")
soname=$(readelf -d "$lib" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[ "$soname" = "libmaskbake.so.0" ] || fail "soname is '$soname', not libmaskbake.so.0"
[ -L "$libdir/libmaskbake.so" ] && [ -L "$libdir/libmaskbake.so.0" ] || fail "no libmaskbake.so / .so.0 links"
for f in include/maskbake.h include/maskbake/output.h bin/maskbake; do [ -f "$P/$f" ] || fail "not installed: $f"; done
[ -f "$libdir/maskbake/libmaskbake-oiio.so" ] || fail "the OIIO module is not in <libdir>/maskbake"
[ -f "$libdir/pkgconfig/maskbake.pc" ] || fail "no maskbake.pc"
[ -f "$libdir/cmake/maskbake/maskbakeConfig.cmake" ] || fail "no CMake package"

# Exported functions == declared functions.
python3 - "$lib" "$P/include/maskbake.h" "$P"/include/maskbake/*.h <<'PY' || fail "libmaskbake.so's exports differ from the public headers"
import re, subprocess, sys
out = subprocess.run(["nm", "-D", "--defined-only", sys.argv[1]], capture_output=True, text=True, check=True).stdout
exported = {l.split()[-1].split("@")[0] for l in out.splitlines() if l.split()[1] in ("T", "W")}
text = "".join(open(h).read() for h in sys.argv[2:])
declared = set(re.findall(r"^(?!typedef)[a-z][^(\n]*[ *](mb_[a-z0-9_]+)\(", text, re.M))
assert declared, "no declarations found"
extra, missing = exported - declared, declared - exported
assert not extra and not missing, ("exported, not declared: %s; declared, not exported: %s" % (sorted(extra), sorted(missing)))
print("libmaskbake.so exports the %d functions the public headers declare" % len(declared))
PY
for h in "$P"/include/maskbake/*.h; do
    printf '#include <maskbake/%s>\n' "$(basename "$h")" >"$outside/one_header.c"
    cc -std=c11 -Wall -Wextra -Werror -fsyntax-only -I"$P/include" "$outside/one_header.c" ||
        fail "the installed maskbake/$(basename "$h") does not compile on its own"
done

# The example, with pkg-config and with CMake.
export PKG_CONFIG_PATH="$libdir/pkgconfig"
cc -std=c11 -Wall -Wextra -Werror "$MB_SOURCE_DIR/docs/examples/bake.c" -o "$outside/bake-pc" \
    $(pkg-config --cflags --libs maskbake) -Wl,-rpath,"$(pkg-config --variable=libdir maskbake)" ||
    fail "docs/examples/bake.c does not build with pkg-config"
mkdir "$outside/proj"
cat >"$outside/proj/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.20)
project(bake_example C)
find_package(maskbake 0.1 REQUIRED)
add_executable(bake "$MB_SOURCE_DIR/docs/examples/bake.c")
target_link_libraries(bake PRIVATE maskbake::maskbake)
CMAKE
"$CMAKE_COMMAND" -S "$outside/proj" -B "$outside/proj/build" -DCMAKE_PREFIX_PATH="$P" >"$T/cmake.log" 2>&1 &&
    "$CMAKE_COMMAND" --build "$outside/proj/build" >>"$T/cmake.log" 2>&1 ||
    { cat "$T/cmake.log" >&2; fail "docs/examples/bake.c does not build with find_package(maskbake)"; }

mb_fixture well
expect 0 "$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --out "$T/cli" --size 32 --samples 64 \
    --metallic 0.5 --outputs mask --quiet
oiiotool --iconfig oiio:UnassociatedAlpha 1 "$T/cli/mask.png" --ch 1 -o "$T/cli_ao.png"
for exe in "$outside/bake-pc" "$outside/proj/build/bake"; do
    out="$T/$(basename "$exe").png"
    rc=0
    # A sanitizer build (scripts/sanitize.sh): the example is not instrumented, so the runtime
    # the library needs is preloaded.
    env -u MASKBAKE_OIIO_MODULE LD_DEBUG=files ${MB_ASAN_PRELOAD:+LD_PRELOAD=$MB_ASAN_PRELOAD} "$exe" \
        "$W/low.obj" "$W/high.ply" "$out" 32 \
        >"$T/out" 2>"$T/ld" || rc=$?
    [ "$rc" -eq 0 ] || { grep -v "^ *[0-9]*:" "$T/ld" >&2; fail "$exe: exit $rc"; }
    # (pkg-config's libdir reads <prefix>/lib/pkgconfig/../../lib: compare real paths)
    loaded=$(sed -n 's/.*file=\([^ ]*libmaskbake-oiio\.so\) .*dynamically loaded.*/\1/p' "$T/ld" | head -1)
    [ -n "$loaded" ] && [ "$(realpath "$loaded")" = "$(realpath "$libdir/maskbake/libmaskbake-oiio.so")" ] ||
        fail "$exe loaded the module '$loaded', not the installed one beside libmaskbake.so"
    grep -q "file=$libdir/libmaskbake.so.0 \|file=[^ ]*/pkgconfig/\.\./\.\./lib/libmaskbake.so.0 \|file=libmaskbake.so.0 " "$T/ld" ||
        fail "$exe did not load libmaskbake.so.0"
    read -r lo hi < <(mb_channel_ranges "$out" | sed -n 2p)
    [ "$lo" -lt 200 ] || fail "$exe: AO of the well is $lo..$hi: nothing occluded"
    oiiotool --iconfig oiio:UnassociatedAlpha 1 "$out" --ch 1 -o "$T/lib_ao.png"
    idiff -fail 0.004 -failpercent 0 "$T/cli_ao.png" "$T/lib_ao.png" >"$T/idiff" ||
        { cat "$T/idiff" >&2; fail "$exe: AO differs from the CLI's by more than one 8-bit step"; }
done

# A whole bake into a folder through the job API.
cc -std=c11 -Wall -Wextra -Werror "$MB_SOURCE_DIR/docs/examples/bake_job.c" -o "$outside/bake-job" \
    $(pkg-config --cflags --libs maskbake) -Wl,-rpath,"$(pkg-config --variable=libdir maskbake)" ||
    fail "docs/examples/bake_job.c does not build with pkg-config"
rc=0
env -u MASKBAKE_OIIO_MODULE ${MB_ASAN_PRELOAD:+LD_PRELOAD=$MB_ASAN_PRELOAD} "$outside/bake-job" \
    "$W/low.obj" "$W/high.ply" "$T/folder/new" 32 >"$T/out" 2>"$T/err" || rc=$?
[ "$rc" -eq 0 ] || { cat "$T/err" >&2; fail "bake_job: exit $rc"; }
for f in mask.png orm.png normal.png model.gltf model.bin report.json .maskbake.owned; do
    [ -f "$T/folder/new/$f" ] || fail "bake_job wrote no $f"
done
grep -q "files in $T/folder/new" "$T/out" || fail "bake_job printed no result: $(cat "$T/out")"
grep -q "note: no metallic source was given.*set it with metallic 0" "$T/err" ||
    fail "bake_job's log did not say the metallic note in job keys: $(cat "$T/err")"
if grep -q -- "--" "$T/err"; then fail "bake_job's messages name command-line flags: $(cat "$T/err")"; fi
python3 - "$T/folder/new" <<'PY' || fail "bake_job's report.json, glTF or record does not list its files"
import json, sys
d = sys.argv[1]
report = json.load(open(d + "/report.json"))
for f in ("mask.png", "orm.png", "normal.png", "model.gltf", "model.bin"):
    assert any(o.endswith("/" + f) for o in report["outputs"]), (f, report["outputs"])
gltf = json.load(open(d + "/model.gltf"))
uris = [i["uri"] for i in gltf["images"]]
assert sorted(uris) == ["normal.png", "orm.png"], uris
assert gltf["materials"][0]["extras"]["hdrp_mask_map"] == "mask.png", gltf["materials"]
owned = open(d + "/.maskbake.owned").read()
for f in ("mask.png", "model.gltf", "report.json"):
    assert f in owned, owned
PY
mb_validate_gltf "$T/folder/new/model.gltf"
oiiotool --iconfig oiio:UnassociatedAlpha 1 "$T/folder/new/mask.png" --ch 1 -o "$T/folder_ao.png"
idiff -fail 0.004 -failpercent 0 "$T/cli_ao.png" "$T/folder_ao.png" >"$T/idiff" ||
    { cat "$T/idiff" >&2; fail "bake_job: AO differs from the CLI's by more than one 8-bit step"; }
mkdir "$T/theirs" && echo "a user's file" >"$T/theirs/mask.png"
rc=0
env -u MASKBAKE_OIIO_MODULE ${MB_ASAN_PRELOAD:+LD_PRELOAD=$MB_ASAN_PRELOAD} "$outside/bake-job" \
    "$W/low.obj" "$W/high.ply" "$T/theirs" 32 >"$T/out" 2>"$T/err" || rc=$?
[ "$rc" -eq 4 ] || fail "bake_job over a user's mask.png: exit $rc, not 4"
grep -q "theirs/mask.png: exists and maskbake did not write it.*; set force to replace it" "$T/err" ||
    fail "bake_job's refusal does not name mask.png and force: $(cat "$T/err")"
[ "$(cat "$T/theirs/mask.png")" = "a user's file" ] || fail "bake_job replaced a user's file"
[ "$(ls -A "$T/theirs")" = "mask.png" ] || fail "bake_job left files beside a refused mask.png: $(ls -A "$T/theirs")"
echo "installed into a temporary prefix; docs/examples/bake.c built with pkg-config and CMake; both bake the CLI's AO;" \
    "docs/examples/bake_job.c bakes the maps, the glTF and report.json into a folder in one call"
