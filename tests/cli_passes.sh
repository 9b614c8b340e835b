#!/usr/bin/env bash
# cli_passes.sh - report.json's `passes`: one entry per pass that ran, with rays, texels,
# seconds and the output channels that needed it, whose rays add up to the `rays` section; a bake with nothing to bake lists none.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_passes

expect 0 "$MB_FIXTURES_BIN" plane "$T/plane"
expect 0 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/plane/high.ply" --out "$T/a" \
    --size 16 --samples 4 --quiet
python3 - "$T/a/report.json" <<'PY' || fail "report.json passes of the default bake"
import json, sys
r = json.load(open(sys.argv[1]))
p = r["passes"]
assert [x["name"] for x in p] == ["projection", "ao", "normal"], p  # mask, orm, normal.png
for x in p:
    assert set(x) == {"name", "rays", "texels", "seconds", "needed_by"}, x
    assert x["texels"] == 256 and x["seconds"] >= 0, x
assert p[0]["rays"] == r["rays"]["projection"] == 256, (p, r["rays"])  # one ray a texel
assert p[1]["rays"] == r["rays"]["ao"] == 4 * 256, (p, r["rays"])
# The output channels that needed each pass, as maskbake plan names them.
assert [x["needed_by"] for x in p] == [["mask.png:G", "orm.png:R", "normal.png:RGB"], ["mask.png:G", "orm.png:R"],
                                       ["normal.png:RGB"]], p
PY

expect 0 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/plane/high.ply" --out "$T/c" \
    --size 16 --quiet --ao 0.5 --outputs mask,orm,gltf
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['passes']==[], r['passes']" \
    "$T/c/report.json" || fail "a bake with nothing to bake lists passes"

echo "cli_passes: ok"
