#!/usr/bin/env bash
# cli_job.sh - `maskbake bake --job`: the example jobs in fixtures/jobs run from any working
# directory (paths resolve against the job's folder), flags override the job, the report states
# every output's sources, and every kind of bad job is exit 3 naming the key path.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_job
mb_job_fixtures
mkdir -p "$T/cwd"
cd "$T/cwd" # not the job's folder: its relative paths must still resolve

stats() { mb_channel_ranges "$1"; }

# channel FILE INDEX : "min max" of that channel.
channel() { stats "$1" | sed -n "$(($2 + 1))p"; }

# The AO job: 16-bit undithered, metallic 0 in R, smoothness 0.25 in A; AO baked into G.
expect 0 "$MASKBAKE" bake --job "$J/well-ao.json" --out "$T/a" --quiet
for f in mask.png orm.png model.gltf model.bin report.json; do
    [ -s "$T/a/$f" ] || fail "well-ao: missing $f"
done
[ "$(channel "$T/a/mask.png" 0)" = "0 0" ] || fail "well-ao: R is not metallic 0: $(channel "$T/a/mask.png" 0)"
[ "$(channel "$T/a/mask.png" 3)" = "16384 16384" ] || fail "well-ao: A is not 0.25: $(channel "$T/a/mask.png" 3)"
python3 - "$T/a/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["options"]["width"] == 64 and r["options"]["samples"] == 32 and r["seed"] == 7, r["options"]
assert r["rays"]["ao"] == 32 * r["covered_texels"] > 0, r["rays"]
ch = r["options"]["channels"]
assert ch["metallic"] == 0 and ch["smoothness"] == 0.25 and ch["ao"] == "ao", ch
outs = {o["file"]: o for o in r["options"]["outputs"]}
assert set(outs) == {"mask.png", "orm.png"}, outs
assert outs["mask.png"]["layout"] == "hdrp-mask" and outs["mask.png"]["channels"]["g"] == "ao", outs
# The ORM map reads the same sources: R the AO, G 1 - smoothness, B metallic.
orm = outs["orm.png"]["channels"]
assert orm["r"] == "ao" and orm["g"] == 0.75 and orm["b"] == 0, orm
assert r["inputs"]["low"].endswith("/jobs/../well/low.obj"), r["inputs"]
assert r["notes"] == [], r["notes"]  # metallic was given
PY

# Flags override the job, whatever their order; the same seed gives the same AO bits.
expect 0 "$MASKBAKE" bake --smoothness 0.8 --job "$J/well-ao.json" --out "$T/b" --quiet
want=$(python3 -c "print(round(0.8 * 65535))")
[ "$(channel "$T/b/mask.png" 3)" = "$want $want" ] || fail "--smoothness did not override the job"
[ "$(channel "$T/b/mask.png" 1)" = "$(channel "$T/a/mask.png" 1)" ] || fail "the AO changed with the smoothness"

# Constants only: no high poly named or read, no ray traced; folded expressions.
expect 0 "$MASKBAKE" bake --job "$J/constants.json" --out "$T/c" --quiet
[ "$(stats "$T/c/mask.png" | tr '\n' ' ')" = "65535 65535 65535 65535 49151 49151 16384 16384 " ] ||
    fail "constants: $(stats "$T/c/mask.png" | tr '\n' ' ')"
python3 - "$T/c/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["rays"] == {"projection": 0, "ao": 0, "thickness": 0}, r["rays"]
assert r["inputs"]["high"] is None and r["options"]["width"] == 32 and r["options"]["height"] == 16
PY
# The glTF carries the ORM map, factors 1.
python3 - "$T/c/model.gltf" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
m = g["materials"][0]
assert m["pbrMetallicRoughness"]["metallicRoughnessTexture"]["index"] == m["occlusionTexture"]["index"]
assert g["images"][0]["uri"] == "orm.png" and m["extras"]["hdrp_mask_map"] == "mask.png", g["images"]
assert "normalTexture" not in m
PY

# Custom outputs: a custom layout (TGA), an EXR of expressions, a resampled half-size mask.
expect 0 "$MASKBAKE" bake --job "$J/custom-outputs.json" --out "$T/d" --quiet --seed 3 --channels-exr
for f in mask.png packed.tga ao_curve.exr mask_small.png ao.exr; do
    [ -s "$T/d/$f" ] || fail "custom-outputs: missing $f"
done
[ ! -e "$T/d/model.gltf" ] || fail "custom-outputs: a glTF was written though the list has none"
oiiotool --info "$T/d/mask_small.png" | grep -Eq "32 x +32, 4 channel, uint16" || fail "mask_small.png: $(oiiotool --info "$T/d/mask_small.png")"
oiiotool --info "$T/d/packed.tga" | grep -Eq "64 x +64, 4 channel, uint8 targa" || fail "packed.tga: $(oiiotool --info "$T/d/packed.tga")"
oiiotool --info "$T/d/ao_curve.exr" | grep -Eq "64 x +64, 2 channel, float" || fail "ao_curve.exr: $(oiiotool --info "$T/d/ao_curve.exr")"
# ao.exr holds the AO exactly as baked; the expressions of it agree texel by texel.
oiiotool "$T/d/ao.exr" --powc 2 -o "$T/ao2.exr"
oiiotool "$T/d/ao_curve.exr" --ch 1 -o "$T/curve_g.exr"
idiff -fail 1e-6 "$T/ao2.exr" "$T/curve_g.exr" >/dev/null || fail "gamma(ao, 2) differs from ao^2"
python3 - "$T/d/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
outs = {o["file"]: o for o in r["options"]["outputs"]}
assert outs["ao_curve.exr"]["channels"] == {"r": "smoothstep(ao, 0.3, 0.7)", "g": "gamma(ao, 2)"}, outs
assert outs["packed.tga"]["channels"]["g"] == "invert(remap(ao, 0.2, 0.9))", outs["packed.tga"]
assert outs["packed.tga"]["channels"]["a"] == 1, outs["packed.tga"]
assert outs["mask_small.png"]["channels"]["b"] == 1, outs["mask_small.png"]
PY

# ---------------------------------------------------------------- bad jobs: exit 3, key path

# bad_job NAME JSON EXPECTED : writes the job to $T/jobs/NAME.json, expects exit 3 and EXPECTED
# (a fixed string) in the one-line error.
cp "$MB_SOURCE_DIR/fixtures/well/low.obj" "$T/jobs/low.obj"
bad_job() {
    printf '%s\n' "$2" > "$T/jobs/$1.json"
    expect 3 "$MASKBAKE" bake --job "$T/jobs/$1.json" --out "$T/bad" --quiet
    grep -qF -- "$3" "$T/err" || fail "$1: expected '$3' in: $(cat "$T/err")"
    [ "$(wc -l < "$T/err")" -eq 1 ] || fail "$1: the error is not one line: $(cat "$T/err")"
    [ ! -e "$T/bad" ] || fail "$1: something was written"
}
bad_job typo '{"low": "low.obj", "outputs": ["mask", {"layout": "hdrp-mask", "file": "m2.png", "channels": {"a": "normal-varience"}}]}' \
    "jobs/typo.json: outputs[1].channels.a: unknown signal 'normal-varience' (did you mean 'normal-variance'?)"
bad_job key '{"low": "low.obj", "sampels": 64}' "key.json: sampels: unknown key (did you mean 'samples'?)"
bad_job type '{"low": "low.obj", "samples": "64"}' "type.json: samples: expected a whole number, not a string"
bad_job range '{"low": "low.obj", "samples": 0}' "range.json: samples: '0' is not a whole number in 1..1048576"
bad_job flag '{"low": "low.obj", "floor": 1}' "flag.json: floor: expected true or false, not a whole number"
bad_job chan '{"low": "low.obj", "channels": {"smothness": 0.5}}' "channels.smothness: unknown channel (did you mean 'smoothness'?)"
bad_job chantype '{"low": "low.obj", "channels": {"metallic": true}}' "channels.metallic: expected a source"
bad_job expr '{"low": "low.obj", "channels": {"smoothness": "min(ao, 1"}}' \
    "channels.smoothness: expected ')' to close min( at column 10 of 'min(ao, 1'"
bad_job const '{"low": "low.obj", "channels": {"metallic": 2}}' "channels.metallic: constant 2 is outside [0, 1]"
bad_job nolow '{"low": "missing.obj", "channels": {"ao": 1}}' "nolow.json: low: $T/jobs/missing.obj: cannot read"
bad_job missing '{"low": "low.obj", "high": "nope.ply"}' "missing.json: high: $T/jobs/nope.ply: cannot read"
bad_job image '{"low": "low.obj", "channels": {"ao": 1, "detail_mask": "paint.png"}}' \
    "image.json: channels.detail_mask: $T/jobs/paint.png: cannot read image"
bad_job outkey '{"low": "low.obj", "outputs": [{"layout": "hdrp-mask", "file": "x.png", "chanels": {}}]}' \
    "outputs[0].chanels: unknown key (did you mean 'channels'?)"
bad_job outname '{"low": "low.obj", "outputs": ["mask", "nromal"]}' "outputs[1]: unknown output 'nromal' (did you mean 'normal'?)"
bad_job outlayout '{"low": "low.obj", "outputs": [{"layout": "hdrp-mask,", "file": "x.png"}]}' "outputs[0].layout: layout"
bad_job outslot '{"low": "low.obj", "outputs": [{"layout": "gltf-orm", "file": "x.png", "channels": {"a": 1}}]}' \
    "outputs[0].channels.a: layout gltf-orm has 3 channels"
bad_job outfile '{"low": "low.obj", "outputs": [{"layout": "normal", "file": "../x.png"}]}' "outputs[0].file: '../x.png' is not a plain file name"
bad_job outdup '{"low": "low.obj", "outputs": ["mask", {"layout": "gltf-orm", "file": "mask.png"}]}' \
    "outputs[1]: mask.png is also written by"
bad_job outfmt '{"low": "low.obj", "outputs": [{"layout": "normal", "file": "n.tga", "depth": 16}]}' "TGA is 8-bit only"
bad_job outdepth '{"low": "low.obj", "outputs": [{"layout": "normal", "file": "n.png", "depth": 16, "format": "u8"}]}' \
    "outputs[0].depth: depth 16 contradicts format \"u8\""
bad_job json '{"low": "low.obj",, }' "json.json:1:"
bad_job dupkey '{"low": "low.obj", "low": "low.obj"}' "dupkey.json:1:"
bad_job array '["low.obj"]' "array.json: a job is a JSON object of settings"
bad_job nested '{"low": "low.obj", "job": "other.json"}' "nested.json: job: unknown key"
expect 3 "$MASKBAKE" bake --job "$T/jobs/absent.json" --out "$T/bad"
grep -qF "absent.json: cannot read the job" "$T/err" || fail "a missing job: $(cat "$T/err")"

# A flag fixes what the job got wrong: the job's missing high poly is not read when --high is given.
printf '{"low": "low.obj", "high": "nope.ply", "size": 16, "samples": 4}\n' > "$T/jobs/fixed.json"
expect 0 "$MASKBAKE" bake --job "$T/jobs/fixed.json" --high "$MB_SOURCE_DIR/fixtures/well/high.ply" --out "$T/e" --quiet

mb_finish
echo "cli_job: ok"
