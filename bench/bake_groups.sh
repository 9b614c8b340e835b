#!/usr/bin/env bash
# bake_groups.sh - what bake groups cost on a many-part asset: N x N spheres (radius 0.6, 1 apart,
# so each pushes into its neighbours), each part a low sphere (16 x 8) with its own UV cell and a
# high sphere (LON x LON/2, radius 0.62). Three bakes of the same files at SIZE, SAMPLES AO rays:
#   ungrouped       one scene of the whole high poly (what one scene with a geometry mask per group
#                   builds and traces, less the rays' mask rejections; it bleeds)
#   --ao-scope group  one scene per group, of its own high part
#   --ao-scope all    one scene per group, its part plus the rest as AO-only occluders
# and prints the scene build and bake seconds each (report.json; wall seconds, 2 threads).
# usage: bash bench/bake_groups.sh [N] [LON] [SIZE] [SAMPLES]   (defaults 6 96 512 32)
set -euo pipefail
N=${1:-6} LON=${2:-96} SIZE=${3:-512} SAMPLES=${4:-32}
here=$(cd "$(dirname "$0")/.." && pwd)
MASKBAKE=${MASKBAKE:-$here/build/maskbake}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 - "$work" "$N" "$LON" <<'PY'
import math, sys
T, N, LON = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def sphere(c, r, nlon, nlat, cell):
    v, vt, f = [], [], []
    for j in range(nlat + 1):
        th = math.pi * j / nlat
        for i in range(nlon + 1):
            ph = 2 * math.pi * i / nlon
            v.append((c[0] + r * math.sin(th) * math.cos(ph), r * math.cos(th), c[1] + r * math.sin(th) * math.sin(ph)))
            vt.append(((cell[0] + 0.05 + 0.9 * i / nlon) / N, (cell[1] + 0.05 + 0.9 * (1 - j / nlat)) / N))
    for j in range(nlat):
        for i in range(nlon):
            a = j * (nlon + 1) + i
            b = a + nlon + 1
            if j > 0:
                f.append((a, a + 1, b))
            if j < nlat - 1:
                f.append((a + 1, b + 1, b))
    return v, vt, f
for side, r, nlon, suffix in (("low", 0.6, 16, "_low"), ("high", 0.62, LON, "_high")):
    with open(f"{T}/{side}.obj", "w") as out:
        base = 0
        for gx in range(N):
            for gy in range(N):
                v, vt, f = sphere((gx, gy), r, nlon, nlon // 2, (gx, gy))
                out.write(f"o part{gx}_{gy}{suffix}\n")
                out.writelines("v %.9g %.9g %.9g\n" % p for p in v)
                if side == "low":
                    out.writelines("vt %.9g %.9g\n" % t for t in vt)
                    out.writelines("f %d/%d %d/%d %d/%d\n" % sum(((base + k + 1,) * 2 for k in tri), ()) for tri in f)
                else:
                    out.writelines("f %d %d %d\n" % tuple(base + k + 1 for k in tri) for tri in f)
                base += len(v)
PY
"$MASKBAKE" info "$work/high.obj" | head -2
printf '%-18s %8s %12s %10s %10s\n' bake groups scene_build bake total
for run in "ungrouped:" "group:--groups name --ao-scope group" "all:--groups name --ao-scope all"; do
    name=${run%%:*} flags=${run#*:}
    # shellcheck disable=SC2086
    "$MASKBAKE" bake --low "$work/low.obj" --high "$work/high.obj" --out "$work/$name" --size "$SIZE" \
        --samples "$SAMPLES" --threads 2 --metallic 0 --quiet $flags
    python3 - "$work/$name/report.json" "$name" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = r['seconds']
groups = len(r['groups']['groups']) if 'groups' in r else 1
print('%-18s %8d %12.2f %10.2f %10.2f' % (sys.argv[2], groups, s['scene_build'], s['bake'], s['total']))
PY
done
