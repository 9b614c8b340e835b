#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: install, build, and bake the bundled demo fixture.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
out="${1:-demo-out}"
build_dir="${MB_BUILD_DIR:-build}"
# The demo job (fixtures/demo/job.json): AO baked, smoothness derived from the spread of the
# sculpt's normals under each texel (base 0.6), the detail mask off in the sculpt's cavities,
# metallic 0; mask map, ORM map, normal map and glTF.
"$build_dir/maskbake" bake --job fixtures/demo/job.json --out "$out"
echo "demo: outputs are in $(cd "$out" && pwd): mask.png (HDRP mask map), orm.png, normal.png, model.gltf, report.json"
