#!/usr/bin/env bash
# pack_gltf_validate: the Khronos glTF validator finds zero errors and zero warnings in
# mb_gltf_export's output (.gltf + .bin and .glb) for low polys loaded from glTF and from OBJ,
# and in mb_gltf_save_mesh's output. A negative control proves the validator really reads the
# external files. Exit 77 (SKIP) when node or the validator package is not installed.
set -euo pipefail
tool="${MB_GLTF_EXPORT_TOOL:?}"
validator="${MB_SOURCE_DIR:?}/scripts/validate_gltf.mjs"
command -v node >/dev/null 2>&1 || { echo "SKIP: node not installed"; exit 77; }

source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch pack_gltf_validate
mkdir -p "$T/in"

validate() {
  local rc=0
  node "$validator" "$@" || rc=$?
  if [ $rc -eq 77 ]; then echo "SKIP: gltf-validator not installed"; exit 77; fi
  return $rc
}

# A hand-written OBJ cube: shared corner vertices, quads, a six-chart atlas with one chart
# mirrored, and no normals (the export computes welded ones).
cat > "$T/in/cube.obj" <<'OBJ'
v -1 -1 -1
v  1 -1 -1
v -1  1 -1
v  1  1 -1
v -1 -1  1
v  1 -1  1
v -1  1  1
v  1  1  1
vt 0.02 0.52
vt 0.31 0.52
vt 0.31 0.98
vt 0.02 0.98
vt 0.35 0.52
vt 0.64 0.52
vt 0.64 0.98
vt 0.35 0.98
vt 0.69 0.52
vt 0.98 0.52
vt 0.98 0.98
vt 0.69 0.98
vt 0.02 0.02
vt 0.31 0.02
vt 0.31 0.48
vt 0.02 0.48
vt 0.35 0.02
vt 0.64 0.02
vt 0.64 0.48
vt 0.35 0.48
vt 0.98 0.02
vt 0.69 0.02
vt 0.69 0.48
vt 0.98 0.48
f 2/1 4/2 8/3 6/4
f 1/5 5/6 7/7 3/8
f 3/9 7/10 8/11 4/12
f 1/13 2/14 6/15 5/16
f 5/17 6/18 8/19 7/20
f 1/21 3/22 4/23 2/24
OBJ

# Low polys from the fixture generator: the sculpt's cube-sphere (seams, hard edges) as OBJ
# and as GLB (written by mb_gltf_save_mesh), and the UV sphere (a seam at u = 0/1) as GLB.
"$MB_FIXTURES_BIN" sculpt "$T/in/sculpt_obj" --triangles 2000 --format obj >/dev/null
"$MB_FIXTURES_BIN" sculpt "$T/in/sculpt_glb" --triangles 2000 --format glb >/dev/null
"$MB_FIXTURES_BIN" spheres "$T/in/spheres_glb" --triangles 2000 --format glb >/dev/null

inputs=("$T/in/cube.obj" "$T/in/sculpt_obj/low.obj" "$T/in/sculpt_glb/low.glb" "$T/in/spheres_glb/low.glb")
outputs=()
i=0
for in in "${inputs[@]}"; do
  for fmt in gltf glb; do
    out="$T/out$i-$fmt"
    mkdir -p "$out"
    flag=""
    [ "$fmt" = glb ] && flag="--glb"
    "$tool" "$in" "$out/model.$fmt" $flag --images
    outputs+=("$out/model.$fmt")
  done
  i=$((i + 1))
done
[ -f "$T/out0-gltf/model.bin" ] || fail "model.bin missing next to model.gltf"
if ls -A "$T"/out* | grep -q '\.tmp-'; then fail "temporary files left behind"; fi

# Every export and the fixture GLBs written by mb_gltf_save_mesh: zero errors and warnings.
validate "${outputs[@]}" "$T/in/sculpt_glb/low.glb" "$T/in/spheres_glb/low.glb"

# Negative control: without its ORM image the export must fail validation.
mkdir -p "$T/control"
cp "$T/out0-gltf/model.gltf" "$T/out0-gltf/model.bin" "$T/control/"
rc=0
validate "$T/control/model.gltf" >/dev/null || rc=$?
if [ $rc -ne 1 ]; then fail "the validator accepted a glTF whose orm.png is missing (rc $rc)"; fi
echo "pack_gltf_validate: ${#outputs[@]} exports valid"
