#!/usr/bin/env bash
# cli_quality.sh - `maskbake bake --quality`: each preset resolves to its samples and
# supersampling in report.json, explicit flags and job keys override a preset, adaptive sampling
# replaces its fixed count, and an unknown preset is a one-line usage error.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_quality
mb_fixture well

bake() { "$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --size 16 --outputs mask --quiet "$@"; }

# check DIR SAMPLES SUPERSAMPLE : the report's resolved options.
check() {
    python3 - "$T/$1/report.json" "$2" "$3" <<'PY' || fail "$1: report options"
import json, sys
o = json.load(open(sys.argv[1]))["options"]
assert (o["samples"], o["supersample"]) == (int(sys.argv[2]), int(sys.argv[3])), o
PY
}

expect 0 bake --out "$T/none"
check none 64 1
expect 0 bake --out "$T/draft" --quality draft
check draft 16 1
expect 0 bake --out "$T/production" --quality production
check production 256 2
expect 0 bake --out "$T/reference" --quality reference --size 8
check reference 4096 4
# Explicit flags win over the preset, in either order.
expect 0 bake --out "$T/override" --samples 32 --quality production
check override 32 2
expect 0 bake --out "$T/override2" --quality reference --supersample 1 --samples 8
check override2 8 1
# A job's quality is a preset too, and a flag overrides the job's samples.
cat >"$T/job.json" <<JSON
{"low": "$W/low.obj", "high": "$W/high.ply", "size": 16, "quality": "production", "outputs": ["mask"]}
JSON
expect 0 "$MASKBAKE" bake --job "$T/job.json" --out "$T/job" --quiet
check job 256 2
# With --ao-error the preset's count does not apply (the two exclude each other).
expect 0 bake --out "$T/adaptive" --quality production --ao-error 0.05
python3 - "$T/adaptive/report.json" <<'PY' || fail "adaptive: report"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["options"]["supersample"] == 2, r["options"]
assert "adaptive" in r and r["adaptive"], r.keys()
PY
expect 2 bake --out "$T/bad" --quality best
[ "$(wc -l <"$T/err")" -eq 1 ] || fail "unknown preset: more than one line on stderr"
grep -q "draft, production or reference" "$T/err" || fail "unknown preset not explained: $(cat "$T/err")"
echo "cli_quality: ok"
