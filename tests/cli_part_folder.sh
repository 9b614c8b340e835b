#!/usr/bin/env bash
# cli_part_folder.sh - bake groups from one file a part: --low and --high naming folders, each
# file a part named by its stem. A folder of two part files bakes with --groups name to the same
# bits as the same parts in one OBJ with o lines; a changed part file makes --skip-unchanged
# rebake; an empty folder, a file that is no mesh and a symbolic link inside are exit 3 naming
# them. Every input is generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-part-folder

python3 - "$T" <<'PY'
import math, os, sys
T = sys.argv[1]
def sphere(c, r, nlon, nlat, u0=None):
    """A UV sphere around c; with u0 its UVs fill [u0, u0 + 0.5] x [0, 1]."""
    v, vt, f = [], [], []
    for j in range(nlat + 1):
        th = math.pi * j / nlat
        for i in range(nlon + 1):
            ph = 2 * math.pi * i / nlon
            v.append((c[0] + r * math.sin(th) * math.cos(ph), c[1] + r * math.cos(th), c[2] + r * math.sin(th) * math.sin(ph)))
            if u0 is not None:
                vt.append((u0 + 0.5 * (0.02 + 0.96 * i / nlon), 0.02 + 0.96 * (1 - j / nlat)))
    for j in range(nlat):
        for i in range(nlon):
            a = j * (nlon + 1) + i
            f += [(a, a + 1, a + nlon + 2), (a, a + nlon + 2, a + nlon + 1)]
    return v, vt, f
def obj(parts):
    """OBJ text of [(name or None, (v, vt, f))], vertices numbered on across parts."""
    out, base = [], 1
    for name, (v, vt, f) in parts:
        if name:
            out.append("o " + name)
        out += ["v %.7f %.7f %.7f" % p for p in v]
        out += ["vt %.6f %.6f" % t for t in vt]
        if vt:
            out += ["f %d/%d %d/%d %d/%d" % tuple(x + base for t in tri for x in (t, t)) for tri in f]
        else:
            out += ["f %d %d %d" % tuple(t + base for t in tri) for tri in f]
        base += len(v)
    return "\n".join(out) + "\n"
# Two parts that touch: a bolt through a plate-like sphere, so ungrouped they shade each other.
low = {"bolt": sphere((0, 0, 0), 0.5, 24, 12, 0.0), "plate": sphere((0.6, 0, 0), 0.5, 24, 12, 0.5)}
high = {"bolt": sphere((0, 0, 0), 0.51, 64, 32), "plate": sphere((0.6, 0, 0), 0.51, 64, 32)}
for d in ("lowparts", "highparts", "empty", "junk", "linked"):
    os.makedirs(os.path.join(T, d))
for name in ("bolt", "plate"):
    open("%s/lowparts/%s_low.obj" % (T, name), "w").write(obj([(None, low[name])]))
    open("%s/highparts/%s_high.obj" % (T, name), "w").write(obj([(None, high[name])]))
open(T + "/low.obj", "w").write(obj([("bolt_low", low["bolt"]), ("plate_low", low["plate"])]))
open(T + "/high.obj", "w").write(obj([("bolt_high", high["bolt"]), ("plate_high", high["plate"])]))
open(T + "/junk/bolt_high.obj", "w").write(obj([(None, high["bolt"])]))
open(T + "/junk/notes.txt", "w").write("not a mesh\n")
open(T + "/linked/bolt_high.obj", "w").write(obj([(None, high["bolt"])]))
os.symlink(T + "/highparts/plate_high.obj", T + "/linked/plate_high.obj")
PY

COMMON=(--groups name --size 32 --samples 8 --outputs mask --channels-exr --threads 2)
expect 0 "$MASKBAKE" bake --low "$T/lowparts" --high "$T/highparts" --out "$T/folders" "${COMMON[@]}"
expect 0 "$MASKBAKE" bake --low "$T/low.obj" --high "$T/high.obj" --out "$T/files" "${COMMON[@]}"
for f in mask.png ao.exr coverage.exr miss.exr; do
    [ -f "$T/files/$f" ] || continue
    cmp -s "$T/folders/$f" "$T/files/$f" || fail "$f: the part folders bake other bits than one OBJ with o lines"
done
cmp -s "$T/folders/mask.png" "$T/files/mask.png" || fail "mask.png differs"
python3 - "$T/folders/report.json" <<'PY' || fail "the folders' groups in report.json"
import json, sys
r = json.load(open(sys.argv[1]))
names = sorted(g["name"] for g in r["groups"]["groups"])
assert names == ["bolt", "plate"], r["groups"]
PY
# Grouped, each part sees only its own high part; ungrouped the other one occludes: the test
# has teeth only if the two bakes differ.
expect 0 "$MASKBAKE" bake --low "$T/lowparts" --high "$T/highparts" --out "$T/ungrouped" --size 32 --samples 8 \
    --outputs mask --threads 2
! cmp -s "$T/folders/mask.png" "$T/ungrouped/mask.png" || fail "grouping changed nothing (the test has no teeth)"

# --skip-unchanged sees every part file: unchanged is skipped, one changed part file rebakes.
expect 0 "$MASKBAKE" bake --low "$T/lowparts" --high "$T/highparts" --out "$T/skip" "${COMMON[@]}" --skip-unchanged
expect 0 "$MASKBAKE" bake --low "$T/lowparts" --high "$T/highparts" --out "$T/skip" "${COMMON[@]}" --skip-unchanged
grep -q "is up to date" "$T/out" || fail "an unchanged part folder rebaked: $(cat "$T/out")"
# A hidden file (a file manager's .DS_Store) is no part: still up to date.
echo x >"$T/highparts/.DS_Store"
expect 0 "$MASKBAKE" bake --low "$T/lowparts" --high "$T/highparts" --out "$T/skip" "${COMMON[@]}" --skip-unchanged
grep -q "is up to date" "$T/out" || fail "a hidden file in a part folder made it rebake: $(cat "$T/out")"
rm "$T/highparts/.DS_Store"
sed -i '1s/^v \([-0-9.]*\) /v 0.0001 /' "$T/highparts/plate_high.obj"
expect 0 "$MASKBAKE" bake --low "$T/lowparts" --high "$T/highparts" --out "$T/skip" "${COMMON[@]}" --skip-unchanged
! grep -q "is up to date" "$T/out" || fail "a changed part file was not rebaked"
grep -q "texels covered" "$T/out" || fail "no bake after a part file changed: $(cat "$T/out") $(cat "$T/err")"

# The bake may not write into a part folder (its files would be read back as parts): exit 2,
# named, nothing made there.
one_line_error 2 "--out: $T/highparts/baked lies inside the part folder $T/highparts (--high)" \
    "$MASKBAKE" bake --low "$T/lowparts" --high "$T/highparts" --out "$T/highparts/baked" "${COMMON[@]}"
[ ! -e "$T/highparts/baked" ] || fail "a refused bake made its folder inside the part folder"

# What a part folder may not hold, named; nothing is written.
one_line_error 3 "$T/empty: is a directory with no mesh files in it" \
    "$MASKBAKE" bake --low "$T/lowparts" --high "$T/empty" --out "$T/bad1" "${COMMON[@]}"
one_line_error 3 "$T/junk/notes.txt: is not a mesh file" \
    "$MASKBAKE" bake --low "$T/lowparts" --high "$T/junk" --out "$T/bad2" "${COMMON[@]}"
one_line_error 3 "$T/linked/plate_high.obj: is a symbolic link in the part folder" \
    "$MASKBAKE" bake --low "$T/lowparts" --high "$T/linked" --out "$T/bad3" "${COMMON[@]}"
for d in bad1 bad2 bad3; do
    [ ! -e "$T/$d" ] || fail "$d: a failed bake left its folder"
done
one_line_error 3 "$T/junk/notes.txt: is not a mesh file" "$MASKBAKE" info "$T/junk"
echo "cli_part_folder: ok"
