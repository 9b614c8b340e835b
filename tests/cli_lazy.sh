#!/usr/bin/env bash
# cli_lazy.sh - OpenImageIO is loaded lazily (pack/image_module.c): --help, plan and info never
# map it; a bake does. A missing, broken or foreign module fails the commands that need images
# with exit 1 and one line naming the file, before any output is written, while the others still
# work. The module is found next to the executable, in the build tree, and in an installed tree
# that was moved.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
: "${MB_WRONG_ABI_MODULE:?}" "${MB_BUILD_DIR:?}" "${CMAKE_COMMAND:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_lazy
"$MB_FIXTURES_BIN" plane "$T/plane" >/dev/null
mb_fixture well
BAKE=(bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --samples 4 --quiet)

# mapped NAME CMD... : runs CMD under LD_DEBUG=files (exit 0 expected) and prints "yes" when the
# dynamic loader opened a library whose name contains NAME, else "no".
mapped() {
    local name=$1
    shift
    local rc=0
    LD_DEBUG=files "$@" >"$T/out" 2>"$T/ld" || rc=$?
    [ "$rc" -eq 0 ] || { grep -v "^ *[0-9]*:" "$T/ld" >&2; fail "exit $rc: $*"; }
    if grep -q "file=[^ ]*$name" "$T/ld"; then echo yes; else echo no; fi
}

# one_line_naming PATH : the stderr of the last expect is one line and names PATH.
one_line_naming() {
    [ "$(wc -l <"$T/err")" -eq 1 ] || { cat "$T/err" >&2; fail "stderr is not one line"; }
    grep -qF -- "$1" "$T/err" || { cat "$T/err" >&2; fail "stderr does not name $1"; }
}

# --- what each command maps
for cmd in "--help" "plan --low $T/plane/low.obj --high $T/plane/high.ply" "info $T/plane/low.obj"; do
    # shellcheck disable=SC2086
    [ "$(mapped libOpenImageIO "$MASKBAKE" $cmd)" = no ] || fail "maskbake $cmd maps libOpenImageIO"
    # shellcheck disable=SC2086
    [ "$(mapped libmaskbake-oiio "$MASKBAKE" $cmd)" = no ] || fail "maskbake $cmd loads the module"
done
# The control: a bake does map it (so the checks above can fail).
[ "$(mapped libOpenImageIO "$MASKBAKE" "${BAKE[@]}" --out "$T/mapped")" = yes ] ||
    fail "a bake does not map libOpenImageIO: the LD_DEBUG check proves nothing"
[ -f "$T/mapped/mask.png" ] || fail "the bake wrote no mask.png"
# A bake that --skip-unchanged finds up to date writes nothing, so it does not load the module;
# one that is not up to date does.
cp "$T/mapped/report.json" "$T/report-before.json"
[ "$(mapped libmaskbake-oiio "$MASKBAKE" "${BAKE[@]}" --out "$T/mapped" --skip-unchanged)" = no ] ||
    fail "an up-to-date bake loads the module"
cmp -s "$T/mapped/report.json" "$T/report-before.json" || fail "the up-to-date rerun baked again"
[ "$(mapped libmaskbake-oiio "$MASKBAKE" "${BAKE[@]}" --samples 8 --out "$T/mapped" --skip-unchanged)" = yes ] ||
    fail "a changed bake with --skip-unchanged does not load the module"

# --- a module that is missing, not a library, or from another build
echo "not a library" > "$T/broken.so"
for module in "$T/none/libmaskbake-oiio.so" "$T/broken.so" "$MB_WRONG_ABI_MODULE"; do
    export MASKBAKE_OIIO_MODULE=$module
    expect 0 "$MASKBAKE" --help
    expect 0 "$MASKBAKE" plan --low "$T/plane/low.obj" --high "$T/plane/high.ply"
    grep -q "^projection" "$T/out" || fail "plan printed no passes without the module"
    expect 0 "$MASKBAKE" info "$T/plane/low.obj"
    grep -q "^triangles: *128$" "$T/out" || fail "info without the module"
    expect 1 "$MASKBAKE" "${BAKE[@]}" --out "$T/unwritten"
    one_line_naming "$module"
    [ ! -e "$T/unwritten" ] || fail "a bake without the module created its output folder"
    expect 1 "$MASKBAKE" pack --r 0.5 --g 1 --size 4x4 -o "$T/packed.png"
    one_line_naming "$module"
    [ ! -e "$T/packed.png" ] || fail "pack without the module wrote its output"
done
grep -q "ABI version" "$T/err" || fail "the wrong-ABI module is not reported as such"
unset MASKBAKE_OIIO_MODULE

# --- where the module is looked for
# The executable's folder first: a foreign module there is taken (and refused by name), even
# though the build tree holds a good one.
mkdir -p "$T/bin"
cp "$MASKBAKE" "$T/bin/maskbake"
cp "$MB_WRONG_ABI_MODULE" "$T/bin/libmaskbake-oiio.so"
expect 1 "$T/bin/maskbake" "${BAKE[@]}" --out "$T/bin-out"
one_line_naming "$T/bin/libmaskbake-oiio.so"
# Without one there, an executable inside the build tree takes the build tree's.
rm "$T/bin/libmaskbake-oiio.so"
case "$(realpath "$T")/" in
"$(realpath "$MB_BUILD_DIR")"/*)
    expect 0 "$T/bin/maskbake" "${BAKE[@]}" --out "$T/bin-out"
    [ -f "$T/bin-out/mask.png" ] || fail "no mask.png from the build tree's module"
    ;;
esac

# An installed tree outside the build tree, moved after installing: <bin>/../lib/maskbake.
outside=$(mktemp -d "${TMPDIR:-/tmp}/mb_cli_lazy.XXXXXX")
trap 'rc=$?; rm -rf "$outside"; mb_cleanup $rc' EXIT
"$CMAKE_COMMAND" --install "$MB_BUILD_DIR" --prefix "$outside/first" >/dev/null
mv "$outside/first" "$outside/moved"
installed=$(find "$outside/moved" -name maskbake -type f)
module=$(find "$outside/moved" -name libmaskbake-oiio.so)
[ -n "$installed" ] && [ -n "$module" ] || fail "install put no maskbake or no module under $outside"
[ "$(dirname "$module")" = "$(dirname "$installed")/../lib/maskbake" ] ||
    [ "$(realpath "$(dirname "$module")")" = "$(realpath "$(dirname "$installed")/../lib/maskbake")" ] ||
    fail "the module is installed at $module, not in <bin>/../lib/maskbake"
[ "$(mapped libmaskbake-oiio "$installed" "${BAKE[@]}" --out "$T/inst-out")" = yes ] &&
    grep -q "file=$outside/moved/[^ ]*libmaskbake-oiio.so" "$T/ld" ||
    fail "the installed maskbake did not load the installed module"
[ -f "$T/inst-out/mask.png" ] || fail "no mask.png from the installed maskbake"
# Its folder alone, with no module anywhere it looks: exit 1 naming where it looked.
mkdir "$outside/alone"
cp "$installed" "$outside/alone/maskbake"
configured=$(sed -n 's/^#define MB_OIIO_INSTALL_DIR "\(.*\)"$/\1/p' "$MB_BUILD_DIR/generated/image_module_paths.h")
if [ ! -e "$configured/libmaskbake-oiio.so" ]; then
    expect 1 "$outside/alone/maskbake" "${BAKE[@]}" --out "$T/alone-out"
    one_line_naming "$outside/alone/libmaskbake-oiio.so"
    grep -q "not found" "$T/err" || fail "a missing module is not reported as not found"
    expect 0 "$outside/alone/maskbake" info "$T/plane/low.obj"
fi
