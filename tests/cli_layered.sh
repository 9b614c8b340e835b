#!/usr/bin/env bash
# cli_layered.sh - a layered high poly as real production models are built, baked with the
# defaults: the structure of DamagedHelmet, ogre and Wuson (bench/real_assets.sh measures those)
# in a generated stand-in. The high poly is an outer shell (a sphere of radius 1) over an
# enclosed part (a sphere of radius 0.975, like a helmet's padding) with a panel floating 0.02
# above the hull; the low poly is a band of a sphere of radius 0.985, nearer the enclosed part
# than the shell. The reference is analytic: the shell is convex, so every texel of it that the
# panel does not shade bakes AO exactly 1.
# - defaults (cage-first): no texel AO 0, no miss, mean AO above 0.9, no warning;
# - --projection nearest bakes the enclosed part black, and the warning names the flag;
# - under nearest every hit is counted as not the outside-in first hit, and warned of; the count
#   is exact on a plane whose left half has a panel over it;
# - the same high poly with every triangle's winding reversed bakes the same AO (--backface flip).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-layered

python3 - "$T" <<'PY'
import math, sys
T = sys.argv[1]
def sphere(r, nlon, nlat, lat0=0.0, lat1=math.pi, base=1, uv=False):
    v, vt, f = [], [], []
    for j in range(nlat + 1):
        th = lat0 + (lat1 - lat0) * j / nlat
        for i in range(nlon + 1):
            ph = 2 * math.pi * i / nlon
            v.append((r * math.sin(th) * math.cos(ph), r * math.cos(th), r * math.sin(th) * math.sin(ph)))
            vt.append((i / nlon, 1 - j / nlat))
    for j in range(nlat):
        for i in range(nlon):
            a = base + j * (nlon + 1) + i
            b, c, d = a + 1, a + nlon + 2, a + nlon + 1
            f += [(a, b, c), (a, c, d)]  # counter-clockwise seen from outside
    return v, vt, f
def panel(r, base):  # a patch over longitude 0..25 degrees, latitude 80..100 degrees
    v, f = [], []
    for j in range(5):
        th = math.radians(80 + 5 * j)
        for i in range(6):
            ph = math.radians(5 * i)
            v.append((r * math.sin(th) * math.cos(ph), r * math.cos(th), r * math.sin(th) * math.sin(ph)))
    for j in range(4):
        for i in range(5):
            a = base + j * 6 + i
            f += [(a, a + 1, a + 7), (a, a + 7, a + 6)]
    return v, f
def write(path, v, f, vt=None):
    out = ["v %.7f %.7f %.7f" % p for p in v]
    if vt:
        out += ["vt %.6f %.6f" % t for t in vt]
        out += ["f %d/%d %d/%d %d/%d" % (a, a, b, b, c, c) for a, b, c in f]
    else:
        out += ["f %d %d %d" % t for t in f]
    open(path, "w").write("\n".join(out) + "\n")
ov, _, of = sphere(1.0, 96, 48)
iv, _, inner = sphere(0.975, 96, 48, base=len(ov) + 1)
pv, pf = panel(1.02, len(ov) + len(iv) + 1)
v, f = ov + iv + pv, of + inner + pf
write(T + "/high.obj", v, f)
write(T + "/high_reversed.obj", v, [(a, c, b) for a, b, c in f])
lv, lvt, lf = sphere(0.985, 64, 24, math.radians(30), math.radians(150), uv=True)
write(T + "/low.obj", lv, lf, lvt)
PY

COMMON=(--low "$T/low.obj" --size 48 --samples 16 --metallic 0 --outputs ao --channels-exr)
figures() { # DIR: "covered zero misses" from report.json, and the share of covered texels with AO 1
    python3 - "$1" <<'PY'
import json, sys
r = json.load(open(sys.argv[1] + "/report.json"))
print(r["covered_texels"], r["ao_zero_texels"], r["miss_texels"])
PY
}
expect 0 "$MASKBAKE" bake --high "$T/high.obj" --out "$T/default" "${COMMON[@]}"
! grep -q "baked AO exactly 0" "$T/err" || fail "defaults warn of black texels: $(cat "$T/err")"
! grep -q "are not the first surface met" "$T/err" || fail "defaults warn of disagreements: $(cat "$T/err")"
read -r covered zero misses <<<"$(figures "$T/default")"
[ "$covered" -gt 1000 ] && [ "$zero" -eq 0 ] && [ "$misses" -eq 0 ] ||
    fail "defaults: $covered covered, $zero with AO 0, $misses missed (expected none black, none missed)"
# The analytic reference: AO 1 wherever the panel does not shade the shell.
read -r open <<<"$(oiiotool "$T/default/ao.exr" --printstats | sed -n 's/.*Stats Avg: *\([0-9.]*\).*/\1/p')"
python3 -c "import sys; sys.exit(0 if float('$open') > 0.9 else 1)" || fail "defaults: mean AO $open, expected above 0.9 (the shell is convex)"

# Today's other rule lands on the enclosed sphere and bakes it black; the warning says so.
expect 0 "$MASKBAKE" bake --high "$T/high.obj" --out "$T/nearest" "${COMMON[@]}" --projection nearest
read -r covered zero misses <<<"$(figures "$T/nearest")"
[ $((zero * 2)) -gt "$covered" ] || fail "--projection nearest: only $zero of $covered texels AO 0 (the test has no teeth)"
grep -q "baked AO exactly 0 .*--projection cage-first" "$T/err" || fail "no layering warning: $(cat "$T/err")"
# Every hit is the enclosed sphere, under the shell the ray met first: all disagree, and say so.
python3 - "$T/nearest/report.json" "$T/default/report.json" <<'PY' || fail "outside_in_disagreements in report.json"
import json, sys
near, default = (json.load(open(p)) for p in sys.argv[1:])
assert near["projection_hits"] > 1000 and near["outside_in_disagreements"] == near["projection_hits"], near
assert default["outside_in_disagreements"] == 0, default["outside_in_disagreements"]
assert near["rays"]["projection"] == default["rays"]["projection"], "the count costs rays"
PY
grep -q "are not the first surface met coming in from --ray-front outside: .*--projection cage-first" "$T/err" ||
    fail "no outside-in warning under --projection nearest: $(cat "$T/err")"

# The count is exact: a 16 x 16 plane over a floor 0.01 below it, with a panel 0.015 above its
# left half. nearest takes the floor everywhere; where the panel is, the ray met the panel first.
python3 - "$T" <<'PY'
import sys
T = sys.argv[1]
open(T + "/plane_low.obj", "w").write("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                      "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")
open(T + "/plane_high.obj", "w").write("v -0.2 -0.2 -0.01\nv 1.2 -0.2 -0.01\nv 1.2 1.2 -0.01\nv -0.2 1.2 -0.01\n"
                                       "v -0.2 -0.2 0.015\nv 0.5 -0.2 0.015\nv 0.5 1.2 0.015\nv -0.2 1.2 0.015\n"
                                       "f 1 2 3\nf 1 3 4\nf 5 6 7\nf 5 7 8\n")
PY
PLANE=(--low "$T/plane_low.obj" --high "$T/plane_high.obj" --size 16 --samples 4 --outputs ao --ray-front 0.05 --ray-back 0.05)
expect 0 "$MASKBAKE" bake "${PLANE[@]}" --out "$T/plane-nearest" --projection nearest
python3 - "$T/plane-nearest/report.json" <<'PY' || fail "the plane's count"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["projection_hits"] == 256 and r["outside_in_disagreements"] == 128, (r["projection_hits"], r["outside_in_disagreements"])
PY
grep -q "50.0% of the projection hits (128 of 256) are not the first surface met" "$T/err" ||
    fail "the plane's warning: $(cat "$T/err")"
expect 0 "$MASKBAKE" bake "${PLANE[@]}" --out "$T/plane-first"
! grep -q "are not the first surface met" "$T/err" || fail "cage-first warns of disagreements: $(cat "$T/err")"

# Reversed winding bakes like the right one under the defaults.
expect 0 "$MASKBAKE" bake --high "$T/high_reversed.obj" --out "$T/reversed" "${COMMON[@]}"
expect 0 "$MASKBAKE" compare "$T/default/ao.exr" "$T/reversed/ao.exr" --max-rmse 0.01 --max-bias 0.002
