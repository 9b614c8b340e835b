#!/usr/bin/env bash
# CLI test of maskbake-fixtures: it writes the files it names, lists the fixtures with their
# answers, and rejects bad usage with exit code 2.
set -euo pipefail
: "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_fixtures

# --list names every fixture, each with an answer or a statement that there is none.
"$MB_FIXTURES_BIN" --list >"$T/list.txt"
for name in plane well trench wall spheres sculpt seam-cube hard-plane well-inside-out helmet-uvs tiled-box painted-plane two-materials; do
    grep -q "^$name " "$T/list.txt" || fail "--list lacks $name"
done
grep -q "^well .*r^2/(r^2+h^2)" "$T/list.txt" || fail "--list lacks the well's answer"
[ "$(wc -l <"$T/list.txt")" -eq 13 ] || fail "--list has $(wc -l <"$T/list.txt") lines"
"$MB_FIXTURES_BIN" --help | grep -q "^usage: maskbake-fixtures" || fail "--help"

# Usage errors exit 2 and write nothing.
expect 2 "$MB_FIXTURES_BIN" no-such-fixture "$T/bad"
grep -q "no-such-fixture" "$T/err" || fail "bad name not named in the message"
[ ! -e "$T/bad" ] || fail "a usage error created the output directory"
expect 2 "$MB_FIXTURES_BIN"
expect 2 "$MB_FIXTURES_BIN" well
expect 2 "$MB_FIXTURES_BIN" well "$T/bad" --format fbx
expect 2 "$MB_FIXTURES_BIN" sculpt "$T/bad" --triangles lots
expect 2 "$MB_FIXTURES_BIN" sculpt "$T/bad" --triangles
expect 2 "$MB_FIXTURES_BIN" well "$T/bad" --triangles 1000
expect 2 "$MB_FIXTURES_BIN" well "$T/bad" --bogus
[ ! -e "$T/bad" ] || fail "a usage error created the output directory"

# Default formats: low.obj (with UVs) and binary high.ply, nothing else left behind.
"$MB_FIXTURES_BIN" well "$T/well" >/dev/null
[ -s "$T/well/low.obj" ] || fail "no low.obj"
[ -s "$T/well/high.ply" ] || fail "no high.ply"
[ "$(ls -A "$T/well" | sort | tr '\n' ' ')" = "high.ply low.obj " ] || fail "stray files: $(ls -A "$T/well")"
grep -q '^vt ' "$T/well/low.obj" || fail "low.obj has no UVs"
faces=$(grep -c '^f ' "$T/well/low.obj")
[ "$faces" -eq 128 ] || fail "well low.obj has $faces faces, want 128 (8 x 8 quads)"
head -c 300 "$T/well/high.ply" | grep -aq '^format binary' || fail "high.ply is not binary"
head -c 300 "$T/well/high.ply" | grep -aq '^element face' || fail "high.ply has no faces"

# --format and --triangles; rerunning into an existing directory overwrites.
"$MB_FIXTURES_BIN" sculpt "$T/sculpt" --triangles 3000 --format glb >"$T/out.txt"
[ -s "$T/sculpt/low.glb" ] && [ -s "$T/sculpt/high.glb" ] || fail "no glb files"
[ "$(head -c 4 "$T/sculpt/low.glb")" = "glTF" ] || fail "low.glb is not a GLB"
grep -q "high.glb (3072 triangles)" "$T/out.txt" || fail "unexpected triangle count: $(cat "$T/out.txt")"
"$MB_FIXTURES_BIN" seam-cube "$T/sculpt" --format obj >/dev/null
[ "$(grep -c '^f ' "$T/sculpt/high.obj")" -eq 12 ] || fail "seam-cube high.obj does not have 12 faces"

for name in plane trench wall spheres hard-plane well-inside-out helmet-uvs tiled-box; do
    args=()
    [ "$name" = spheres ] && args=(--triangles 2000)
    "$MB_FIXTURES_BIN" "$name" "$T/$name" "${args[@]}" >/dev/null || fail "$name"
    [ -s "$T/$name/low.obj" ] && [ -s "$T/$name/high.ply" ] || fail "$name files"
done

# An unwritable output directory is an output error (4).
if [ "$(id -u)" -ne 0 ]; then
    mkdir "$T/ro" && chmod 500 "$T/ro"
    expect 4 "$MB_FIXTURES_BIN" plane "$T/ro/sub"
    chmod 700 "$T/ro"
fi
echo "cli_fixtures: ok"
