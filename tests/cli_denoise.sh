#!/usr/bin/env bash
# cli_denoise.sh - `--denoise off|on` and the job key `denoise`: report.json records it, its
# seconds and its entry in `passes` (no rays), `maskbake plan` lists it, a denoised bake differs
# from a raw one and is the same for 1 and 2 threads, and a sharded bake refuses it (exit 2).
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
"$MASKBAKE" plan --low "$T/well/low.obj" --high "$T/well/high.ply" --denoise on --size 32 --outputs mask \
    >"$T/plan.txt" 2>/dev/null || fail "plan --denoise on"
grep -q '^denoise ' "$T/plan.txt" || fail "plan does not list the denoiser"
expect 2 "$MASKBAKE" bake "${common[@]}" --out "$T/shard" --denoise on --shard 1/2
grep -q "sharded bake cannot be denoised" "$T/err" || fail "the shard refusal does not say why"
expect 2 "$MASKBAKE" bake "${common[@]}" --out "$T/bad" --denoise maybe
echo "cli_denoise: ok"
