#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: install, build, and bake the bundled demo fixture.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
out="${1:-demo-out}"
build_dir="${MB_BUILD_DIR:-build}"
"$build_dir/maskbake" bake --low fixtures/demo/low.obj --high fixtures/demo/high.ply \
  --out "$out" --size 1024 --samples 64
echo "demo: outputs are in $(cd "$out" && pwd): mask.png (HDRP mask map), orm.png, model.gltf, report.json"
