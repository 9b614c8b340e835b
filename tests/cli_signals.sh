#!/usr/bin/env bash
# cli_signals.sh - the HDRP Lit set through the CLI: the new outputs and the hdrp-lit set bake
# end to end, are in `maskbake plan`, the preview sheet and report.json (ranges, ray counts);
# no new pass runs or traces a ray when nothing asks for one; the files are the same bytes for
# any thread count; an 8-bit height map is warned about; bad values are one-line errors.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_signals

expect 0 "$MB_FIXTURES_BIN" well "$T/well"
expect 0 "$MB_FIXTURES_BIN" two-materials "$T/mat" --format glb
W=(--low "$T/well/low.obj" --high "$T/well/high.ply" --size 24 --samples 16)

# Nothing asks for them: the default bake's plan and report have none of the new passes, and
# every ray is a projection or AO ray (no thickness ray).
expect 0 "$MASKBAKE" plan "${W[@]}" --json
python3 - "$T/out" <<'PY' || fail "the default plan runs a new pass"
import json, sys
p = json.load(open(sys.argv[1]))
names = [x["name"] for x in p["passes"]]
assert names == ["projection", "ao", "normal"], names
PY
expect 0 "$MASKBAKE" bake "${W[@]}" --out "$T/default" --quiet
python3 - "$T/default/report.json" <<'PY' || fail "the default bake's report"
import json, sys
r = json.load(open(sys.argv[1]))
assert [x["name"] for x in r["passes"]] == ["projection", "ao", "normal"], r["passes"]
assert r["rays"]["thickness"] == 0 and "ranges" not in r, r["rays"]
PY

# The whole Lit set and every other new map, from one job file.
cat >"$T/lit.json" <<JSON
{"low": "$T/well/low.obj", "high": "$T/well/high.ply", "size": 24, "samples": 16, "channels": {"metallic": 0},
 "thickness_distance": 0.5, "outputs": ["hdrp-lit", "object-normal", "position", "id", "gltf"]}
JSON
expect 0 "$MASKBAKE" plan --job "$T/lit.json"
for p in bent-normal thickness height object-normal position id; do
    grep -q "^$p " "$T/out" || fail "plan does not list $p: $(cat "$T/out")"
done
grep -q "BentNormalMap.png:RGB" "$T/out" || fail "plan: the ao pass is not needed by the bent normal: $(cat "$T/out")"
for threads in 1 2; do
    expect 0 "$MASKBAKE" bake --job "$T/lit.json" --out "$T/lit$threads" --threads "$threads" --preview --quiet
done
for f in MaskMap NormalMap BentNormalMap HeightMap ThicknessMap DetailMap object_normal position id; do
    [ -f "$T/lit1/$f.png" ] || fail "no $f.png in $(ls "$T/lit1")"
    cmp -s "$T/lit1/$f.png" "$T/lit2/$f.png" || fail "$f.png differs between 1 and 2 threads"
done
oiiotool --info "$T/lit1/HeightMap.png" | grep -q uint16 || fail "HeightMap.png is not 16-bit"
oiiotool --info "$T/lit1/position.png" | grep -q uint16 || fail "position.png is not 16-bit"
python3 - "$T/lit1/report.json" <<'PY' || fail "report.json of the Lit set"
import json, sys
r = json.load(open(sys.argv[1]))
passes = {x["name"]: x for x in r["passes"]}
for p in ["bent-normal", "thickness", "height", "object-normal", "position", "id"]:
    assert p in passes, passes.keys()
assert passes["bent-normal"]["rays"] == 0 and passes["thickness"]["rays"] == r["rays"]["thickness"] > 0
assert "BentNormalMap.png:RGB" in passes["ao"]["needed_by"], passes["ao"]
g = r["ranges"]
assert g["thickness"]["distance"] == 0.5, g
h = g["height"]
assert h["min"] <= h["max"] and abs(h["amplitude"] - (h["max"] - h["min"])) < 1e-12 and not h["given"], h
assert g["position"]["min"] == [-4.0, -1.0, -4.0] and g["position"]["max"] == [4.0, 0.0, 4.0], g["position"]
assert g["id"]["source"] == "part" and len(g["id"]["regions"]) == 1, g["id"]
PY
[ -f "$T/lit1/preview.png" ] || fail "no preview sheet"
# The sheet labels every new map's channels with its signals (report.json's sources).
python3 - "$T/lit1/report.json" <<'PY' || fail "report.json does not state the new maps' sources"
import json, sys
r = json.load(open(sys.argv[1]))
text = json.dumps(r["options"]["outputs"])
for s in ["bent-normal.x", "thickness", "height", "object-normal.z", "position.y", "id.b"]:
    assert s in text, (s, text[:400])
PY

# ID by material: the two-material plane's two regions, named, with their colours; a given
# height range is recorded as given.
expect 0 "$MASKBAKE" bake --low "$T/mat/low.glb" --high "$T/mat/high.glb" --size 16 --samples 4 --quiet \
    --outputs id,height --height-range=-0.5,0.5 --out "$T/ids"
python3 - "$T/ids/report.json" <<'PY' || fail "report.json of an id bake"
import json, sys
r = json.load(open(sys.argv[1]))
ids = r["ranges"]["id"]
assert ids["source"] == "material" and [x["name"] for x in ids["regions"]] == ["metal", "paint"], ids
assert ids["regions"][0]["hex"] != ids["regions"][1]["hex"], ids
assert r["ranges"]["height"]["min"] == -0.5 and r["ranges"]["height"]["given"], r["ranges"]["height"]
PY

# An 8-bit height map is baked but warned about; bad values are usage errors naming them.
cat >"$T/h8.json" <<JSON
{"low": "$T/mat/low.glb", "high": "$T/mat/high.glb", "size": 8, "outputs": [{"layout": "height", "file": "h.png", "depth": 8}]}
JSON
expect 0 "$MASKBAKE" bake --job "$T/h8.json" --out "$T/h8" --quiet
grep -q "warning: .*h.png holds the height in 8 bits" "$T/err" || fail "no 8-bit height warning: $(cat "$T/err")"
expect 2 "$MASKBAKE" plan --low "$T/mat/low.glb" --outputs height --height-range 1,0
grep -q "is not MIN,MAX with MIN < MAX" "$T/err" || fail "--height-range 1,0: $(cat "$T/err")"
expect 2 "$MASKBAKE" plan --low "$T/mat/low.glb" --outputs id --id-source colour
grep -q "is not default, material, part or vertex-color" "$T/err" || fail "--id-source colour: $(cat "$T/err")"
expect 2 "$MASKBAKE" plan --low "$T/mat/low.glb" --outputs bent-normals
grep -q "did you mean 'bent-normal'" "$T/err" || fail "no hint for bent-normals: $(cat "$T/err")"
expect 3 "$MASKBAKE" bake --low "$T/mat/low.glb" --high "$T/mat/high.glb" --outputs id --id-source vertex-color \
    --out "$T/novc" --quiet
grep -q "no vertex colours" "$T/err" || fail "id by vertex colour without colours: $(cat "$T/err")"

echo "cli_signals: ok"
