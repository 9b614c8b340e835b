#!/usr/bin/env bash
# Bakes the demo sculpt with every mask-map channel derived and writes docs/demo-mask-derived.png:
# the four channels side by side (R metallic = smoothstep(curvature, 0.6, 0.9), an edge-wear
# mask; G AO; B cavity; A normal-variance smoothness from a base of 0.6), 256 x 256 each.
# Needs a build (scripts/build.sh); about 5 s of baking on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${MB_BUILD_DIR:-build}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
timeout 600 "$build_dir/maskbake" bake --low fixtures/demo/low.obj --high fixtures/demo/high.ply \
    --out "$tmp/bake" --size 512 --samples 64 --outputs mask --quiet \
    --metallic "smoothstep(curvature, 0.6, 0.9)" --ao ao --detail-mask cavity \
    --smoothness normal-variance --base-smoothness 0.6
for c in R G B A; do
    oiiotool --iconfig oiio:UnassociatedAlpha 1 "$tmp/bake/mask.png" --ch "$c" --resize 256x256 -d uint8 \
        -o "$tmp/$c.png"
done
mkdir -p docs
oiiotool "$tmp/R.png" "$tmp/G.png" "$tmp/B.png" "$tmp/A.png" --mosaic:pad=4 2x2 -d uint8 -o docs/demo-mask-derived.png
echo "demo-derived: docs/demo-mask-derived.png (R G / B A of mask.png)"
