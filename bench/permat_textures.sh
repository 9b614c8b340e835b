#!/usr/bin/env bash
# permat_textures.sh - what the texture sets of one run cost when they read the high poly's
# textures: Khronos' DamagedHelmet (CC BY 4.0; not committed, see docs/testing.md: its 2048^2
# JPEGs embedded) baked onto a 3000-triangle decimation of itself that keeps its UVs
# (bench/decimate --uv keep, as bench/textured_scan.sh makes it) split into 4 materials by
# triangle order, --per-material at SIZE^2 with metallic and
# smoothness read from its textures. Every set samples them through one texture system, so each
# image is decoded and MIP-mapped once a run. With BASELINE=path/to/maskbake (an older build)
# each round runs both, in turn, and the script prints the medians of wall and CPU seconds
# (user + sys) and their ratios, and whether both wrote the same bits.
#
#   [BASELINE=old/maskbake] bash bench/permat_textures.sh ASSETS OUT [SIZE] [ROUNDS]
#
# ASSETS holds DamagedHelmet.glb (as bench/real_assets.sh reads it); without it the script says
# so and exits 0.
set -euo pipefail
assets=${1:?ASSETS folder}
out=${2:?OUT folder}
size=${3:-256}
rounds=${4:-3}
m=${MASKBAKE:-$(cd "$(dirname "$0")/.." && pwd)/${MB_BUILD_DIR:-build}/maskbake}
[ -x "$m" ] || { echo "build maskbake first (scripts/build.sh)" >&2; exit 1; }
[ -z "${BASELINE:-}" ] || [ -x "$BASELINE" ] || { echo "BASELINE=$BASELINE is not executable" >&2; exit 2; }
[ -f "$assets/DamagedHelmet.glb" ] || { echo "permat_textures: $assets/DamagedHelmet.glb missing, skipped"; exit 0; }
mkdir -p "$out"
build=$(dirname "$m")
[ -f "$out/low.obj" ] || "$build/bench/decimate" "$assets/DamagedHelmet.glb" "$out/low.obj" --triangles 3000 --uv keep \
    2>>"$out/log"
python3 - "$out/low.obj" "$out/low4.obj" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines(True)
faces = sum(l.startswith("f ") for l in lines)
per = (faces + 3) // 4
out, seen = [], 0
for l in lines:
    if l.startswith(("usemtl", "mtllib")):
        continue
    if l.startswith("f "):
        if seen % per == 0:
            out.append("usemtl part%d\n" % (seen // per))
        seen += 1
    out.append(l)
open(sys.argv[2], "w").writelines(out)
PY
args=(bake --low "$out/low4.obj" --high "$assets/DamagedHelmet.glb" --per-material --size "$size" --samples 4
      --outputs mask --metallic material.metallic --smoothness 'invert(material.roughness)' --quiet --threads 2
      --force)
: >"$out/times"
for r in $(seq 1 "$rounds"); do
    for which in new ${BASELINE:+baseline}; do
        bin=$m
        [ "$which" = new ] || bin=$BASELINE
        /usr/bin/time -f "$which %e %U %S" -o "$out/one" "$bin" "${args[@]}" --out "$out/$which" 2>/dev/null
        cat "$out/one" >>"$out/times"
    done
done
python3 - "$out/times" <<'PY'
import statistics, sys
wall, cpu = {}, {}
for line in open(sys.argv[1]):
    w, e, u, s = line.split()
    wall.setdefault(w, []).append(float(e))
    cpu.setdefault(w, []).append(float(u) + float(s))
for w in wall:
    print("%-8s wall %.2f s, cpu %.2f s (medians of %d)" % (w, statistics.median(wall[w]), statistics.median(cpu[w]),
                                                          len(wall[w])))
if "baseline" in wall:
    print("new/baseline: wall %.2f, cpu %.2f" % (statistics.median(wall["new"]) / statistics.median(wall["baseline"]),
                                                statistics.median(cpu["new"]) / statistics.median(cpu["baseline"])))
PY
if [ -n "${BASELINE:-}" ]; then
    for k in 0 1 2 3; do
        cmp -s "$out/new/mask_part$k.png" "$out/baseline/mask_part$k.png" && echo "part$k: the same bits" ||
            echo "part$k: DIFFERENT bits"
    done
fi
