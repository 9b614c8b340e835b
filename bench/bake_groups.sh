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
python3 - "$work" "$N" "$LON" "$here/tests" <<'PY'
import sys
T, N, LON = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
sys.path.insert(0, sys.argv[4])
from parts_fixture import sphere, write_obj
cells = [(gx, gy) for gx in range(N) for gy in range(N)]
box = lambda c: (c[0] / N, c[1] / N, (c[0] + 1) / N, (c[1] + 1) / N)
write_obj(f"{T}/low.obj", [(f"part{c[0]}_{c[1]}_low", sphere(c, 0.6, 16, 8, box(c))) for c in cells])
write_obj(f"{T}/high.obj", [(f"part{c[0]}_{c[1]}_high", sphere(c, 0.62, LON, LON // 2, box(c))) for c in cells],
          uvs=False)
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
