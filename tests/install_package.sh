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
#   - docs/examples/bake_folder.c (the output guard, an output set, report.json: the public
#     headers of include/maskbake/) bakes into a folder: it then holds mask.png (the CLI's AO
#     within one 8-bit step) and a report.json listing it, both in the folder's record; a file
#     maskbake did not write in the way is exit 4 and left as it was.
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

# A bake into a folder through the output stage's public headers.
cc -std=c11 -Wall -Wextra -Werror "$MB_SOURCE_DIR/docs/examples/bake_folder.c" -o "$outside/bake-folder" \
    $(pkg-config --cflags --libs maskbake) -Wl,-rpath,"$(pkg-config --variable=libdir maskbake)" ||
    fail "docs/examples/bake_folder.c does not build with pkg-config"
mkdir "$T/folder"
rc=0
env -u MASKBAKE_OIIO_MODULE ${MB_ASAN_PRELOAD:+LD_PRELOAD=$MB_ASAN_PRELOAD} "$outside/bake-folder" \
    "$W/low.obj" "$W/high.ply" "$T/folder" 32 >"$T/out" 2>"$T/err" || rc=$?
[ "$rc" -eq 0 ] || { cat "$T/err" >&2; fail "bake_folder: exit $rc"; }
for f in mask.png report.json .maskbake.owned; do [ -f "$T/folder/$f" ] || fail "bake_folder wrote no $f"; done
python3 - "$T/folder" <<'PY' || fail "bake_folder's report.json or record does not list its mask map"
import json, sys
d = sys.argv[1]
report = json.load(open(d + "/report.json"))
assert any(o.endswith("/mask.png") for o in report["outputs"]), report["outputs"]
assert report["version"], report
owned = open(d + "/.maskbake.owned").read()
assert "mask.png" in owned and "report.json" in owned, owned
PY
oiiotool --iconfig oiio:UnassociatedAlpha 1 "$T/folder/mask.png" --ch 1 -o "$T/folder_ao.png"
idiff -fail 0.004 -failpercent 0 "$T/cli_ao.png" "$T/folder_ao.png" >"$T/idiff" ||
    { cat "$T/idiff" >&2; fail "bake_folder: AO differs from the CLI's by more than one 8-bit step"; }
mkdir "$T/theirs" && echo "a user's file" >"$T/theirs/mask.png"
rc=0
env -u MASKBAKE_OIIO_MODULE ${MB_ASAN_PRELOAD:+LD_PRELOAD=$MB_ASAN_PRELOAD} "$outside/bake-folder" \
    "$W/low.obj" "$W/high.ply" "$T/theirs" 32 >"$T/out" 2>"$T/err" || rc=$?
[ "$rc" -eq 4 ] || fail "bake_folder over a user's mask.png: exit $rc, not 4"
grep -q "mask.png" "$T/err" || fail "bake_folder's error does not name mask.png: $(cat "$T/err")"
[ "$(cat "$T/theirs/mask.png")" = "a user's file" ] || fail "bake_folder replaced a user's file"
[ ! -e "$T/theirs/report.json" ] || fail "bake_folder wrote report.json though the guard refused"
echo "installed into a temporary prefix; docs/examples/bake.c built with pkg-config and CMake; both bake the CLI's AO;" \
    "docs/examples/bake_folder.c bakes mask.png and report.json into a folder's output set"
