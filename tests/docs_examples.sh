#!/usr/bin/env bash
# docs_examples.sh - runs the shell examples of README.md and docs/*.md. The convention (stated in
# docs/testing.md): a fenced block tagged ```sh is run, one after another in page order, by
# `bash -euo pipefail` in a fresh folder per page, and must exit 0; a ```output block right after
# a ```sh block is that block's exact stdout. Blocks tagged otherwise (```text, ```json, ...) and
# indented blocks are illustrations and are not run. Each page's folder holds:
#   low.obj, high.ply         `maskbake-fixtures well .`: the cylindrical well
#   materials/low.glb, materials/high.glb   `maskbake-fixtures two-materials materials --format
#                             glb`: two materials on the low and on the high poly
#   painted/low.obj, painted/high.ply       `maskbake-fixtures painted-plane painted`: vertex
#                             colours on the high poly
#   fixtures/                 a copy of the source tree's, with the meshes its example jobs read
#                             (fixtures/jobs/materials/, fixtures/jobs/painted/) generated
#   build/                    the build tree (build/maskbake, build/maskbake-fixtures)
# and `maskbake` and `maskbake-fixtures` are on PATH.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch docs_examples

bin="$T/bin"
mkdir -p "$bin"
ln -s "$MASKBAKE" "$bin/maskbake"
ln -s "$MB_FIXTURES_BIN" "$bin/maskbake-fixtures"
build_dir="$(cd "$(dirname "$MASKBAKE")" && pwd)"

# extract PAGE DIR : writes DIR/NNN.sh for each ```sh block of PAGE (its first line a comment
# with the page's line number) and DIR/NNN.out for a ```output block that follows one.
extract() {
    awk -v dir="$2" '
        function close_block() { if (file != "") close(file); file = "" }
        /^```/ {
            if (inside) { inside = 0; close_block(); last = kind; next }
            tag = substr($0, 4); inside = 1; kind = tag
            if (tag == "sh") {
                n++; file = sprintf("%s/%03d.sh", dir, n)
                printf "# line %d\n", NR + 1 > file
            } else if (tag == "output" && last == "sh") {
                file = sprintf("%s/%03d.out", dir, n)
                printf "" > file
            } else file = ""
            next
        }
        inside && file != "" { print > file; next }
        !inside && NF { last = "" }
    ' "$1"
}

pages=0
blocks=0
cd "$MB_SOURCE_DIR"
for page in README.md docs/*.md; do
    name="$(echo "$page" | tr '/.' '__')"
    src="$T/src/$name"
    mkdir -p "$src"
    extract "$page" "$src"
    ls "$src"/*.sh >/dev/null 2>&1 || continue
    work="$T/run/$name"
    mkdir -p "$work"
    cp -r "$MB_SOURCE_DIR/fixtures" "$work/fixtures"
    ln -s "$build_dir" "$work/build"
    "$MB_FIXTURES_BIN" well "$work" >/dev/null
    "$MB_FIXTURES_BIN" two-materials "$work/materials" --format glb >/dev/null
    "$MB_FIXTURES_BIN" painted-plane "$work/painted" >/dev/null
    cp -r "$work/materials" "$work/painted" "$work/fixtures/jobs/"
    pages=$((pages + 1))
    for block in "$src"/*.sh; do
        blocks=$((blocks + 1))
        line="$(head -1 "$block" | sed 's/^# line //')"
        log="${block%.sh}.log"
        if ! (cd "$work" && PATH="$bin:$PATH" timeout 120 bash -euo pipefail "$block") >"${block%.sh}.stdout" 2>"$log"; then
            fail "$page:$line: the example exits non-zero: $(tail -3 "$log" | tr '\n' ' ')"
        fi
        if [ -f "${block%.sh}.out" ] && ! diff -u "${block%.sh}.out" "${block%.sh}.stdout" >"$log.diff"; then
            fail "$page:$line: the example's output differs from the page's:
$(cat "$log.diff")"
        fi
    done
done
echo "ran $blocks examples from $pages pages"
# The pages hold runnable examples of every command; an extraction that finds few is broken.
[ "$blocks" -ge 10 ] || fail "only $blocks \`\`\`sh examples found in README.md and docs/"
