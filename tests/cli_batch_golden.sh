#!/usr/bin/env bash
# cli_batch_golden.sh - `maskbake batch --golden DIR`: goldens made by a first batch run; a
# rebake with the same seeds equals them (compare "passed", exit 0, with no limit given, so
# bit for bit); a job baked with another seed and one with another constant metallic fail with
# the file, channel and limit in batch.json, JUnit and one stderr line each (exit 1); an inline
# job (golden folder jobs_2) without its golden is "missing" and fails unless
# --golden-missing ok; index.html shows the compare statuses; --golden-diff writes the
# difference images; the new flags' usage errors are exit 2.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_batch_golden
W="$T/m"
mkdir -p "$W/jobs"
cp "$MB_SOURCE_DIR/fixtures/well/low.obj" "$MB_SOURCE_DIR/fixtures/well/high.ply" "$W/"

# ao: traced AO at 64x64, 8 samples (the noise makes any other seed differ everywhere);
# flat: constants only (no rays), so a changed value is an exact, known difference.
ao_job() {
    cat >"$W/jobs/ao.json" <<JSON
{"low": "../low.obj", "high": "../high.ply", "out": "../out/ao", "size": 64, "samples": 8,
 "seed": $1, "channels": {"metallic": 0}, "outputs": ["mask", "orm"]}
JSON
}
flat_job() {
    cat >"$W/jobs/flat.json" <<JSON
{"low": "../low.obj", "out": "../out/flat", "size": 64,
 "channels": {"metallic": $1, "ao": 1, "smoothness": 0.5}, "outputs": ["mask", "orm"]}
JSON
}
ao_job 3
flat_job 1
cat >"$W/manifest.json" <<'JSON'
{"jobs": ["jobs/ao.json", "jobs/flat.json",
          {"low": "low.obj", "out": "out/inline", "size": 64,
           "channels": {"metallic": 0.25, "ao": 1}, "outputs": ["mask"]}]}
JSON
cd "$W"

# field JOB EXPR : a Python expression over the job's batch.json entry j.
field() {
    python3 -c 'import json,sys; j={j["name"]: j for j in json.load(open("batch.json"))["jobs"]}[sys.argv[1]]; print(eval(sys.argv[2]))' "$1" "$2"
}
compares() { for n in ao flat 'jobs[2]'; do printf '%s/%s ' "$(field "$n" 'j["status"]')" "$(field "$n" 'j["compare"]["status"]')"; done; }

# The goldens: a first run's output folders, under the jobs' golden names.
expect 0 "$MASKBAKE" batch manifest.json
mkdir golden
cp -r out/ao golden/ao
cp -r out/flat golden/flat
cp -r out/inline golden/jobs_2

# A rebake with the same settings (--force, and -j 2 for other thread counts) equals the goldens.
expect 0 "$MASKBAKE" batch manifest.json --golden golden --force -j 2 --junit junit.xml
[ "$(compares)" = "ok/passed ok/passed ok/passed " ] || fail "rebake against the goldens: $(compares)"
[ "$(field ao 'j["compare"]["worst"]["max_abs"]')" = 0.0 ] || fail "the rebake is not bit-identical: $(field ao 'j["compare"]')"
[ "$(field 'jobs[2]' 'j["compare"]["golden"]')" = golden/jobs_2 ] || fail "inline job's golden: $(field 'jobs[2]' 'j["compare"]')"
grep -q '<failure' junit.xml && fail "JUnit has a failure for a passing batch"
[ -s "$T/err" ] && fail "a passing batch wrote to stderr: $(cat "$T/err")"
[ "$(grep -c 'data-key="jobs.[0-9].compare.status">passed' index.html)" = 3 ] || fail "index.html does not show 3 passed compares"
# Cached jobs are compared too.
expect 0 "$MASKBAKE" batch manifest.json --golden golden
[ "$(compares)" = "cached/passed cached/passed cached/passed " ] || fail "cached jobs against the goldens: $(compares)"

# Another seed, another metallic and no golden for the inline job: three failures, exit 1.
ao_job 5
flat_job 0.5
rm -r golden/jobs_2
expect 1 "$MASKBAKE" batch manifest.json --golden golden --max-rmse 0.002 --junit junit.xml --golden-diff
[ "$(compares)" = "failed/failed failed/failed failed/missing " ] || fail "changed jobs: $(compares)"
# The worst channel of each: AO is mask G and ORM R; metallic is mask R and ORM B (0.5 off).
case "$(field ao '"%s %s" % (j["compare"]["worst"]["file"], j["compare"]["worst"]["channel"])')" in
"mask.png G" | "orm.png R") ;;
*) fail "ao's worst channel: $(field ao 'j["compare"]')" ;;
esac
case "$(field flat '"%s %s" % (j["compare"]["worst"]["file"], j["compare"]["worst"]["channel"])')" in
"mask.png R" | "orm.png B") ;;
*) fail "flat's worst channel: $(field flat 'j["compare"]')" ;;
esac
python3 - <<'PY' || fail "flat's figures are not those of metallic 0.5 against 1"
import json
j = {j["name"]: j for j in json.load(open("batch.json"))["jobs"]}["flat"]["compare"]["worst"]
# 0.5 is code 127 or 128 (rounding); texels the bake leaves empty are equal on both sides.
assert min(abs(j["max_abs"] - k / 255) for k in (127, 128)) < 1e-6 and 0.4 < j["rmse"] <= j["max_abs"], j
assert j["bias"] < -0.4, j
PY
for n in ao flat; do
    grep -q "^maskbake batch: $n: golden golden/$n: [a-z]*\.png [RGB]: rmse .* over --max-rmse 0.002" "$T/err" ||
        fail "no stderr line naming $n's file, channel and limit: $(cat "$T/err")"
    [ "$(field $n 'j["error"]')" = "$(field $n '"golden golden/%s: %s" % (j["name"], j["compare"]["message"])')" ] ||
        fail "$n's error is not its compare message: $(field $n 'j')"
done
grep -q '^maskbake batch: jobs\[2\]: golden golden/jobs_2: no such folder$' "$T/err" || fail "no stderr line for the missing golden: $(cat "$T/err")"
[ "$(grep -c '' "$T/err")" = 3 ] || fail "not one stderr line per failed job: $(cat "$T/err")"
python3 - <<'PY' || fail "JUnit failures do not name the file, channel and limit"
import re, xml.etree.ElementTree as ET
suite = ET.parse("junit.xml").getroot().find("testsuite")
assert suite.get("failures") == "3", suite.attrib
msg = {c.get("name"): c.find("failure").get("message") for c in suite.findall("testcase")}
for n in ("ao", "flat"):
    assert re.search(r"golden/%s: (mask|orm)\.png [RGB]: rmse [0-9.]+.* over --max-rmse 0\.002" % n, msg[n]), msg[n]
assert msg["jobs[2]"] == "golden golden/jobs_2: no such folder", msg["jobs[2]"]
PY
for n in ao flat; do
    for f in mask.png orm.png; do
        [ -s "out/$n/compare-diff/$f.diff.png" ] || fail "--golden-diff: out/$n/compare-diff/$f.diff.png not written"
    done
done
grep -q 'data-key="jobs.0.compare.status">failed <span class="rem">[a-z]*\.png [RGB]: rmse' index.html || fail "index.html: ao's failed compare"
grep -q 'data-key="jobs.2.compare.status">missing' index.html || fail "index.html: the missing golden"

# A failed compare stays failed when the job is cached; --golden-missing ok passes the missing one.
expect 1 "$MASKBAKE" batch manifest.json --golden golden --max-rmse 0.002 --golden-missing ok
[ "$(compares)" = "failed/failed failed/failed cached/missing " ] || fail "--golden-missing ok: $(compares)"
field 'jobs[2]' 'j["compare"]["message"]' | grep -q -- "--golden-missing ok" || fail "the passing missing golden is not noted"
# Loose enough limits pass the seed change but not the metallic change.
expect 1 "$MASKBAKE" batch manifest.json --golden golden --max-rmse 0.3 --max-bias 0.05 --golden-missing ok
[ "$(compares)" = "cached/passed failed/failed cached/missing " ] || fail "loose limits: $(compares)"
grep -q "flat: golden golden/flat: .*over --max-rmse 0.3, --max-bias 0.05" "$T/err" || fail "both limits not named: $(cat "$T/err")"

# Usage: the flags need --golden, an existing folder, and known values.
expect 2 "$MASKBAKE" batch manifest.json --max-rmse 0.1
expect 2 "$MASKBAKE" batch manifest.json --golden "$T/nope"
expect 2 "$MASKBAKE" batch manifest.json --golden golden --golden-missing maybe
expect 2 "$MASKBAKE" batch manifest.json --golden golden --max-abs -1
expect 0 "$MASKBAKE" batch --help
for o in --golden --max-rmse --max-abs --psnr-min --max-bias --golden-missing --golden-diff jobs_2; do
    grep -q -- "$o" "$T/out" || fail "batch --help does not document $o"
done
echo "cli_batch_golden: ok"
