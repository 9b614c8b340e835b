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

# An AO-only bake (`--outputs ao`): the projection and the AO pass, nothing else, and the one
# file, the same floats as --channels-exr's ao.exr of a full bake; asked for twice it is one file.
expect 0 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/plane/high.ply" --out "$T/ao" \
    --size 16 --samples 4 --quiet --outputs ao
python3 - "$T/ao/report.json" <<'PY' || fail "report.json passes of an AO-only bake"
import json, sys
r = json.load(open(sys.argv[1]))
assert [(x["name"], x["needed_by"]) for x in r["passes"]] == [("projection", ["ao.exr:R"]), ("ao", ["ao.exr:R"])], r["passes"]
assert [o.rsplit("/", 1)[1] for o in r["outputs"]] == ["ao.exr", "report.json"], r["outputs"]
PY
[ "$(ls "$T/ao" | tr '\n' ' ')" = "ao.exr report.json stamp.json " ] || fail "an AO-only bake wrote $(ls "$T/ao")"
expect 0 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/plane/high.ply" --out "$T/full" \
    --size 16 --samples 4 --quiet --channels-exr --outputs ao,mask --metallic 0
expect 0 "$MASKBAKE" compare "$T/ao/ao.exr" "$T/full/ao.exr"
[ "$(ls "$T/full" | grep -c '^ao')" = 1 ] || fail "--outputs ao with --channels-exr: $(ls "$T/full")"
expect 2 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/plane/high.ply" --out "$T/typo" --outputs a0
grep -q "unknown output 'a0' (did you mean 'ao'?)" "$T/err" || fail "no hint for --outputs a0: $(cat "$T/err")"

echo "cli_passes: ok"
