#!/usr/bin/env bash
# cli_sampler.sh - `maskbake bake --sampler` and adaptive sampling (--ao-error, --samples-min,
# --samples-max): usage errors, the report's sampler and adaptive sections, and the
# ao_rays.exr / ao_error.exr outputs of --channels-exr.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_sampler
mb_fixture well

bake() { "$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --size 24 --quiet "$@"; }

# Usage errors: exit 2 with a one-line message naming the option.
for args in "--sampler halton" "--ao-error 0" "--ao-error 1.5" "--ao-error x" "--samples-min 24 --ao-error 0.1" \
            "--samples-max 12 --ao-error 0.1" "--samples-min 16" "--samples 64 --ao-error 0.1" \
            "--ao-error 0.1 --sampler stratified" "--ao-error 0.1 --samples-min 64 --samples-max 32"; do
    # shellcheck disable=SC2086 # word lists on purpose
    expect 2 bake --out "$T/bad" $args
    [ "$(wc -l <"$T/err")" -eq 1 ] || fail "$args: more than one line on stderr"
    [ ! -e "$T/bad/mask.png" ] || fail "$args: wrote output"
done


# Each sampler bakes and is named in the report; different samplers give different maps.
for s in random stratified sobol; do
    expect 0 bake --out "$T/$s" --sampler "$s" --samples 32 --channels-exr
    python3 - "$T/$s/report.json" "$s" <<'PY' || fail "$s: report"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["options"]["sampler"] == sys.argv[2], r["options"]
assert "adaptive" not in r
assert r["rays"]["ao"] == 24 * 24 * 32, r["rays"]
PY
    [ ! -e "$T/$s/ao_rays.exr" ] || fail "$s: ao_rays.exr without --ao-error"
done
expect 0 bake --out "$T/default" --samples 32
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['options']['sampler'] == 'sobol'" \
    "$T/default/report.json" || fail "the default sampler is not sobol"
if cmp -s "$T/random/mask.png" "$T/sobol/mask.png"; then fail "random and sobol maps are identical"; fi

# Adaptive: the report's rays per texel and histogram agree with ao_rays.exr and rays.ao.
expect 0 bake --out "$T/adaptive" --ao-error 0.05 --samples-min 16 --samples-max 256 --channels-exr
{ [ -f "$T/adaptive/ao_rays.exr" ] && [ -f "$T/adaptive/ao_error.exr" ]; } || fail "adaptive EXRs missing"
oiiotool "$T/adaptive/ao_rays.exr" --printstats >"$T/rays_stats"
oiiotool "$T/adaptive/ao_error.exr" --printstats >"$T/err_stats"
python3 - "$T/adaptive/report.json" "$T/rays_stats" "$T/err_stats" <<'PY' || fail "adaptive report"
import json, re, sys
r = json.load(open(sys.argv[1]))
a = r["adaptive"]
assert a["ao_error"] == 0.05 and a["samples_min"] == 16 and a["samples_max"] == 256, a
hist = {int(k): v for k, v in a["histogram"].items()}
assert sum(hist.values()) == r["covered_texels"] - r["miss_texels"] == 24 * 24, hist
assert all(16 <= k <= 256 and k & (k - 1) == 0 for k in hist), hist
assert sum(k * v for k, v in hist.items()) == r["rays"]["ao"], (hist, r["rays"])
per = a["rays_per_texel"]
assert abs(per["mean"] - r["rays"]["ao"] / (24 * 24)) < 1e-6, per
assert per["p50"] <= per["p99"] <= per["max"] == max(hist), per
stats = open(sys.argv[2]).read()
mean = float(re.search(r"Stats Avg:\s*([0-9.e+-]+)", stats).group(1))
top = float(re.search(r"Stats Max:\s*([0-9.e+-]+)", stats).group(1))
assert abs(mean - per["mean"]) < 1e-3 * per["mean"] and top == per["max"], (mean, top, per)
half = open(sys.argv[3]).read()
hmax = float(re.search(r"Stats Max:\s*([0-9.e+-]+)", half).group(1))
assert abs(hmax - a["half_width"]["max"]) < 1e-6, (hmax, a["half_width"])
assert a["half_width"]["max"] <= 0.05 or max(hist) == 256, a
PY
echo "ok"
