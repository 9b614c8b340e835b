#!/usr/bin/env bash
# cli_denoise.sh - `--denoise off|on` and the job key `denoise`: report.json records it, its
# seconds and its entry in `passes` (no rays), `maskbake plan` lists it, a denoised bake differs
# from a raw one and is the same for 1 and 2 threads, thickness alone is filtered too, and a
# sharded bake refuses it (exit 2).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_denoise

expect 0 "$MB_FIXTURES_BIN" well "$T/well"
common=(--low "$T/well/low.obj" --high "$T/well/high.ply" --size 32 --samples 8 --metallic 0 --quiet
        --outputs mask --channels-exr)
expect 0 "$MASKBAKE" bake "${common[@]}" --out "$T/raw"
expect 0 "$MASKBAKE" bake "${common[@]}" --out "$T/d1" --denoise on --threads 1
printf '{"low": "%s", "high": "%s", "denoise": "on", "size": 32, "samples": 8}\n' \
    "$T/well/low.obj" "$T/well/high.ply" >"$T/job.json"
expect 0 "$MASKBAKE" bake --job "$T/job.json" --out "$T/d2" --threads 2 --metallic 0 --quiet --outputs mask \
    --channels-exr
cmp -s "$T/d1/ao.exr" "$T/d2/ao.exr" || fail "denoised AO differs between 1 and 2 threads (flag and job key)"
cmp -s "$T/raw/ao.exr" "$T/d1/ao.exr" && fail "the denoised AO is the raw AO"
python3 - "$T/raw/report.json" "$T/d1/report.json" <<'PY' || fail "report.json of a denoised bake"
import json, sys
raw, d = (json.load(open(p)) for p in sys.argv[1:])
assert raw["options"]["denoise"] == "off" and d["options"]["denoise"] == "on"
assert raw["seconds"]["denoise"] == 0 and d["seconds"]["denoise"] > 0
assert "denoise" not in [p["name"] for p in raw["passes"]]
e = [p for p in d["passes"] if p["name"] == "denoise"]
assert len(e) == 1 and e[0]["rays"] == 0 and e[0]["texels"] == 32 * 32 and e[0]["needed_by"] == ["mask.png:G", "ao.exr:R"], e
PY
# Thickness alone (a sphere: the well's open surface has no far side): filtered by its own
# values and variance, no AO baked.
expect 0 "$MB_FIXTURES_BIN" spheres "$T/spheres" --triangles 20000
thick=(--low "$T/spheres/low.obj" --high "$T/spheres/high.ply" --size 32 --samples 8 --quiet --outputs thickness)
expect 0 "$MASKBAKE" bake "${thick[@]}" --out "$T/thick_raw"
expect 0 "$MASKBAKE" bake "${thick[@]}" --out "$T/thick_d" --denoise on
cmp -s "$T/thick_raw/thickness.png" "$T/thick_d/thickness.png" && fail "the denoised thickness is the raw thickness"
python3 - "$T/thick_d/report.json" <<'PY' || fail "report.json of a denoised thickness bake"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["options"]["denoise"] == "on"
e = [p for p in d["passes"] if p["name"] == "denoise"]
assert len(e) == 1 and e[0]["needed_by"] == ["thickness.png:R"], e
assert "ao" not in [p["name"] for p in d["passes"]], d["passes"]
PY
"$MASKBAKE" plan --low "$T/well/low.obj" --high "$T/well/high.ply" --denoise on --size 32 --outputs mask \
    >"$T/plan.txt" 2>/dev/null || fail "plan --denoise on"
grep -q '^denoise ' "$T/plan.txt" || fail "plan does not list the denoiser"
expect 2 "$MASKBAKE" bake "${common[@]}" --out "$T/shard" --denoise on --shard 1/2
grep -q "sharded bake cannot be denoised" "$T/err" || fail "the shard refusal does not say why"
expect 2 "$MASKBAKE" bake "${common[@]}" --out "$T/bad" --denoise maybe
echo "cli_denoise: ok"
