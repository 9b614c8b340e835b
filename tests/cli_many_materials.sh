#!/usr/bin/env bash
# cli_many_materials.sh - `maskbake bake --per-material` of a low poly with 19 materials (57 maps)
# with --preview and --report-html: the bake lands whole (no fixed image limit in report.json,
# the preview sheet or the report page), and `maskbake preview` and `maskbake report` work on
# the folder. Every input is generated here.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-many-materials
mb_fixture well # high.ply: the well, whose floor the strips lie on

# The well's floor cut into 19 strips, each its own material over the whole UV square.
python3 - "$T/strips.gltf" 19 <<'PY'
import base64, json, struct, sys
out, n = sys.argv[1], int(sys.argv[2])
pos, uv, idx = b"", b"", b""
for s in range(n):
    x0, x1 = -0.7 + 1.4 * s / n, -0.7 + 1.4 * (s + 1) / n
    pos += struct.pack("<12f", x0, -1, -0.7, x1, -1, -0.7, x1, -1, 0.7, x0, -1, 0.7)
    uv += struct.pack("<8f", 0, 0, 1, 0, 1, 1, 0, 1)
    b = 4 * s
    idx += struct.pack("<6H", b, b + 2, b + 1, b, b + 3, b + 2)
blob = pos + uv + idx
acc = [{"bufferView": 0, "componentType": 5126, "count": 4 * n, "type": "VEC3", "min": [-0.7, -1, -0.7], "max": [0.7, -1, 0.7]},
       {"bufferView": 1, "componentType": 5126, "count": 4 * n, "type": "VEC2"}]
acc += [{"bufferView": 2, "byteOffset": 12 * s, "componentType": 5123, "count": 6, "type": "SCALAR"} for s in range(n)]
doc = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
       "materials": [{"name": "part%02d" % s} for s in range(n)],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2 + s, "material": s} for s in range(n)]}],
       "accessors": acc,
       "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48 * n}, {"buffer": 0, "byteOffset": 48 * n, "byteLength": 32 * n},
                       {"buffer": 0, "byteOffset": 80 * n, "byteLength": 12 * n}],
       "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}]}
open(out, "w").write(json.dumps(doc))
PY

expect 0 "$MASKBAKE" bake --low "$T/strips.gltf" --high "$W/high.ply" --out "$T/pm" --size 32 --samples 4 \
    --metallic 0 --per-material --preview --report-html
for s in $(seq -f "%02g" 0 18); do
    for f in mask orm normal; do
        [ -f "$T/pm/${f}_part$s.png" ] || fail "missing ${f}_part$s.png: $(ls "$T/pm" | head)"
    done
done
[ -f "$T/pm/preview.png" ] && [ -f "$T/pm/report.html" ] || fail "no preview.png or report.html: $(ls "$T/pm" | tail)"
# The page's 3D view embeds every map the model references, not the first few (a build without
# web/'s packages has no 3D view, so nothing to embed).
if [ "${MB_REPORT_3D:-1}" = 1 ]; then
    for s in 00 09 18; do
        grep -q "\"orm_part$s.png\":{" "$T/pm/report.html" || fail "report.html does not embed orm_part$s.png"
    done
else
    mb_skip_part "report.html's 3D view embeds the maps (this build has no 3D view)"
fi
python3 - "$T/pm/report.json" <<'PY' || fail "report.json does not list the 57 maps"
import json, sys
outs = json.load(open(sys.argv[1]))["outputs"]
assert sum(o.endswith(".png") and not o.endswith("preview.png") for o in outs) == 57, outs
PY

# maskbake preview and maskbake report read the folder back.
rm "$T/pm/preview.png"
expect 0 "$MASKBAKE" preview "$T/pm"
grep -q "preview.png: .* x .*, 191 tiles" "$T/out" || fail "preview: $(cat "$T/out") $(cat "$T/err")"
expect 0 "$MASKBAKE" report "$T/pm"
[ "${MB_REPORT_3D:-1}" != 1 ] || grep -q "\"normal_part18.png\":{" "$T/pm/report.html" ||
    fail "maskbake report: normal_part18.png not embedded"
