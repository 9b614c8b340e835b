#!/usr/bin/env bash
# cli_permat_textures.sh - a --per-material bake of a textured high poly: every texture set
# samples the high poly's textures through one texture system, opened once for the run (job/
# job_run.c), and each set's maps are bit for bit those of that material baked alone
# (--material), whose bake opens a system of its own. The high poly is a plane whose material
# has a roughness gradient (map_Pr) and a checker base colour (map_Kd); the low poly is the
# same plane in two materials, x < 0 and x > 0.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_permat_textures
command -v oiiotool >/dev/null || { echo "SKIP: no oiiotool"; exit 77; }
cd "$T"

oiiotool --pattern fill:topleft=0:topright=1:bottomleft=0:bottomright=1 64x64 1 -d uint8 -o rough.png
oiiotool --pattern checker:width=8:height=8:color1=0.9,0.2,0.1:color2=0.1,0.3,0.8 64x64 3 -d uint8 -o albedo.png
python3 - <<'PY'
n = 8
def plane(path, materials, mtllib=None):
    with open(path, "w") as f:
        if mtllib:
            f.write("mtllib %s\n" % mtllib)
        for j in range(n + 1):
            for i in range(n + 1):
                x, z = -1 + 2 * i / n, -1 + 2 * j / n
                f.write("v %g 0 %g\nvt %g %g\n" % (x, z, (x + 1) / 2, (z + 1) / 2))
        at = lambda i, j: j * (n + 1) + i + 1
        for name, keep in materials:
            f.write("usemtl %s\n" % name)
            for j in range(n):
                for i in range(n):
                    if not keep(i):
                        continue
                    a, b, c, d = at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1)
                    f.write("f %d/%d %d/%d %d/%d\n" % (a, a, b, b, c, c))
                    f.write("f %d/%d %d/%d %d/%d\n" % (c, c, b, b, d, d))
plane("high.obj", [("paint", lambda i: True)], "high.mtl")
plane("low.obj", [("left", lambda i: i < n // 2), ("right", lambda i: i >= n // 2)])
open("high.mtl", "w").write("newmtl paint\nKd 1 1 1\nPr 1\nmap_Pr rough.png\nmap_Kd albedo.png\n")
PY

B=(bake --low low.obj --high high.obj --size 64 --samples 4 --threads 2 --quiet --outputs mask
   --smoothness 'invert(material.roughness)' --metallic material.base-color.r)
expect 0 "$MASKBAKE" "${B[@]}" --out sets --per-material
expect 0 "$MASKBAKE" "${B[@]}" --out left --material left
expect 0 "$MASKBAKE" "${B[@]}" --out right --material right
cmp sets/mask_left.png left/mask.png || fail "the left set's mask map differs from the left material baked alone"
cmp sets/mask_right.png right/mask.png || fail "the right set's mask map differs from the right material baked alone"
# The maps read the textures: metallic (R) and smoothness (A) vary over each set.
for f in sets/mask_left.png sets/mask_right.png; do
    mb_channel_ranges "$f" | sed -n '1p;4p' | while read -r lo hi; do
        [ "$lo" -lt "$hi" ] || fail "$f: a channel read from the textures is constant ($lo..$hi)"
    done
done
echo "per-material sets of a textured high poly: each set the bits of its material baked alone"
