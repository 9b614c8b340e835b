#!/usr/bin/env bash
# cli_textures.sh - the high poly's textures through the CLI: an OBJ high poly whose map_Pr
# (-imfchan g) holds roughness 64/255 bakes smoothness code 191 into the mask map with
# --smoothness "invert(material.roughness)"; a map_Pr file that is missing is exit 3 with one
# line naming it and the material, and a bake that reads no material signal does not open it.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_textures

quad() { # FILE [MTL]: the unit square (normal +z), UVs = x, y
    { [ -z "${2:-}" ] || printf 'mtllib %s\n' "$2"
      printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n'
      [ -z "${2:-}" ] || printf 'usemtl scan\n'
      printf 'f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n'; } >"$1"
}
quad "$T/low.obj"
quad "$T/high.obj" high.mtl
printf 'newmtl scan\nmap_Pr -imfchan g rough.png\n' >"$T/high.mtl"
expect 0 "$MASKBAKE" pack --layout gltf-orm --r 1 --g 0.25 --b 0 --size 4x4 -o "$T/rough.png"
B=(--low "$T/low.obj" --high "$T/high.obj" --size 8 --samples 4 --metallic 0 --outputs mask --no-dither --quiet)

expect 0 "$MASKBAKE" bake "${B[@]}" --out "$T/baked" --smoothness "invert(material.roughness)"
a=$(mb_pixel "$T/baked/mask.png" 4 4 | awk '{print $4}')
[ "$a" = 191 ] || fail "smoothness code $a, expected 191 (1 - 64/255)"

rm "$T/rough.png"
one_line_error 3 "rough.png" "$MASKBAKE" bake "${B[@]}" --out "$T/missing" --smoothness "invert(material.roughness)"
grep -qF "material 'scan'" "$T/err" || fail "the error does not name the material: $(cat "$T/err")"
expect 0 "$MASKBAKE" bake "${B[@]}" --out "$T/factors" --smoothness 0.5
mb_finish
