#!/usr/bin/env bash
# cli_mesh_warnings.sh - OBJ, PLY, OFF and STL files that say something the readers read past,
# in a way that changes the bake without a word, load with one warning a rule naming its first
# place ("warning: FILE: ..." from info and bake; report.json's input_warnings):
# - OBJ free-form geometry (curv, curv2, surf) is not read: its line and the statement count;
# - an OBJ mtllib that cannot be read, while the file uses materials;
# - an OBJ usemtl naming a material the (read) mtllib does not define: its line;
# - STL facet normals pointing against the vertex order on most facets (binary and ASCII);
# - OFF and PLY face colours, which vertex-color does not read;
# - an MTL map_Bump (a height map by the format, where Blender writes its normal maps) when the
#   bake reads the high poly's textures: it is not read.
# Files that say nothing wrong warn nothing: usemtl names without a library (names only group
# triangles), STL with zero or agreeing normals, a PLY with vertex colours, an OFF without face
# colours. Every input is generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-mesh-warnings

python3 - "$T" <<'PY'
import struct, sys
T = sys.argv[1]
quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
faces = "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n"
def w(name, text, mode="w"):
    open(T + "/" + name, mode).write(text)
w("freeform.obj", quad + "f 1/1 2/2 3/3\ncstype bspline\ndeg 3\ncurv 0.0 1.0 1 2 3 4\nsurf 0 1 0 1 1 2 3 4\nf 1/1 3/3 4/4\n")
w("nomtl.obj", "mtllib missing.mtl\n" + quad + "usemtl paint\n" + faces)
w("undefined.obj", "mtllib lib.mtl\n" + quad + "usemtl metal\nf 1/1 2/2 3/3\nusemtl paint\nf 1/1 3/3 4/4\n")
w("lib.mtl", "newmtl metal\nKd 0.5 0.5 0.5\nPm 1\n")
w("bumped.obj", "mtllib bumped.mtl\n" + quad + "usemtl skin\n" + faces)
w("bumped.mtl", "newmtl skin\nKd 0.5 0.5 0.5\nmap_Bump -bm 1.0 skin_normal.png\n")
w("names_only.obj", quad + "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 3/3 4/4\n")
tris = [((0, 0, 0), (1, 0, 0), (1, 1, 0)), ((0, 0, 0), (1, 1, 0), (0, 1, 0)), ((0, 1, 0), (1, 1, 0), (1, 2, 0))]
def stl(name, normals):
    b = b"\0" * 80 + struct.pack("<I", len(tris))
    for t, n in zip(tris, normals):
        b += struct.pack("<3f", *n) + b"".join(struct.pack("<3f", *v) for v in t) + b"\0\0"
    w(name, b, "wb")
def stl_ascii(name, normals):
    w(name, "solid s\n" + "".join("facet normal %g %g %g\nouter loop\n" % n + "".join("vertex %g %g %g\n" % v for v in t)
                                  + "endloop\nendfacet\n" for t, n in zip(tris, normals)) + "endsolid s\n")
stl("inside_out.stl", [(0, 0, 1), (0, 0, -1), (0, 0, -1)])      # two of three against the winding
stl_ascii("inside_out_ascii.stl", [(0, 0, -1), (0, 0, 1), (0, 0, -1)])
stl("zero_normals.stl", [(0, 0, 0)] * 3)
stl("one_against.stl", [(0, 0, 1), (0, 0, -1), (0, 0, 1)])      # a minority: no warning
w("face_colors.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3 255 0 0\n")
w("plain.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n")
ply = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n%s"
       "element face 2\nproperty list uchar int vertex_indices\n%send_header\n")
w("face_colors.ply", ply % ("", "property uchar red\nproperty uchar green\nproperty uchar blue\n")
  + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 255 0\n")
w("vertex_colors.ply", ply % ("property uchar red\nproperty uchar green\nproperty uchar blue\n", "")
  + "0 0 0 255 0 0\n1 0 0 255 0 0\n1 1 0 0 255 0\n0 1 0 0 255 0\n3 0 1 2\n3 0 2 3\n")
PY

# warns FILE TEXT: `maskbake info FILE` exits 0 and says exactly one warning, holding TEXT.
warns() {
    expect 0 "$MASKBAKE" info "$T/$1"
    local n
    n=$(grep -c "warning: $T/$1: " "$T/err" || true)
    [ "$n" -eq 1 ] || fail "$1: $n warnings, expected 1: $(cat "$T/err")"
    grep -qF "maskbake info: warning: $T/$1: $2" "$T/err" || fail "$1: the warning lacks '$2': $(cat "$T/err")"
}
quiet() { # FILE: info says no warning
    expect 0 "$MASKBAKE" info "$T/$1"
    ! grep -q "warning" "$T/err" || fail "$1 warns: $(cat "$T/err")"
}

warns freeform.obj "line 12: free-form geometry (curv, curv2, surf: 2 statements) is not read"
warns nomtl.obj "mtllib 'missing.mtl' cannot be read: its materials (usemtl) read as the default material"
warns undefined.obj "line 12: usemtl 'paint' names a material no mtllib defines"
warns inside_out.stl "facet 1: its normal points against the order of its vertices, as on 2 of the 3 facets with a normal"
warns inside_out_ascii.stl "facet 0: its normal points against the order of its vertices, as on 2 of the 3 facets"
warns face_colors.off "line 8: face colours are not read (1 of 2 faces carry one)"
warns face_colors.ply "line 9: face colours (red, green, blue of element face) are not read"
for f in names_only.obj zero_normals.stl one_against.stl plain.off vertex_colors.ply; do quiet "$f"; done

# bake: said on the log as "warning: FILE: ..." and listed in report.json's input_warnings.
expect 0 "$MASKBAKE" bake --low "$T/names_only.obj" --high "$T/freeform.obj" --out "$T/bake" --size 8 --samples 4 \
    --outputs ao
grep -qF "maskbake bake: warning: $T/freeform.obj: line 12: free-form geometry" "$T/err" ||
    fail "bake: no warning about the high poly: $(cat "$T/err")"
mb_input_warning "$T/bake/report.json" "$T/freeform.obj: line 12: free-form geometry" || fail "report.json's input_warnings"

# map_Bump: a bake that reads the high poly's normal (here normal-variance) names it once; one
# that reads no texture (AO only) says nothing of it.
expect 0 "$MASKBAKE" bake --low "$T/names_only.obj" --high "$T/bumped.obj" --out "$T/bump" --size 8 --samples 4 \
    --outputs mask --metallic 0 --smoothness normal-variance
n=$(grep -c "warning: $T/bumped.mtl: line 3: map_Bump is a height map by the MTL format and is not read" "$T/err" || true)
[ "$n" -eq 1 ] || fail "map_Bump: $n warnings, expected 1: $(cat "$T/err")"
expect 0 "$MASKBAKE" bake --low "$T/names_only.obj" --high "$T/bumped.obj" --out "$T/bump_ao" --size 8 --samples 4 \
    --outputs ao
! grep -q "map_Bump" "$T/err" || fail "an AO bake warns of map_Bump: $(cat "$T/err")"
