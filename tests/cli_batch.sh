#!/usr/bin/env bash
# cli_batch.sh - `maskbake batch`: a manifest of small jobs (one failing) gives exit 1, the
# statuses in batch.json and well-formed JUnit; a shared high poly is loaded once and bakes the
# bytes of a job run alone; -j 1 and -j 2 bake the same bytes; a rerun is
# all cached; editing one input rebakes exactly the jobs that read it; --shard-jobs splits the
# jobs by index; SIGTERM mid-batch keeps finished outputs and leaves no temp files.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_batch
W="$T/m"
mkdir -p "$W/jobs" "$T/cwd"
cp "$MB_SOURCE_DIR/fixtures/well/low.obj" "$MB_SOURCE_DIR/fixtures/well/high.ply" "$W/"
cp "$W/low.obj" "$W/low2.obj"

# job NAME LOW [HIGH] : a 64x64 job file; without HIGH its channels are constants (no rays).
job() {
    local high="" ch='"metallic": 1, "ao": 1, "smoothness": 0.5'
    [ -n "${3:-}" ] && { high="\"high\": \"../$3\","; ch='"metallic": 0'; }
    cat >"$W/jobs/$1.json" <<JSON
{"low": "../$2", $high "out": "../out/$1", "size": 64, "samples": 8, "seed": 3,
 "channels": {$ch}, "outputs": ["mask", "orm", "gltf"]}
JSON
}
job ao1 low.obj high.ply
job ao2 low.obj high.ply
job flat1 low2.obj
job flat2 low2.obj
cat >"$W/manifest.json" <<'JSON'
{"jobs": ["jobs/ao1.json", "jobs/ao2.json", "jobs/flat1.json", "jobs/flat2.json",
          {"low": "missing.obj", "out": "out/broken", "size": 64, "channels": {"ao": 1}},
          {"low": "low.obj", "high": "high.ply", "out": "out/inline", "size": 64, "samples": 4}]}
JSON
cd "$T/cwd" # not the manifest's folder: relative paths resolve against it

# status NAME : the job's status in batch.json.
status() {
    python3 -c 'import json,sys; print({j["name"]: j["status"] for j in json.load(open(sys.argv[1]))["jobs"]}[sys.argv[2]])' \
        "$W/batch.json" "$1"
}
statuses() { for n in ao1 ao2 flat1 flat2 'jobs[4]' 'jobs[5]'; do printf '%s ' "$(status "$n")"; done; }

expect 1 "$MASKBAKE" batch "$W/manifest.json" -j 1 --junit "$T/junit.xml"
[ "$(statuses)" = "ok ok ok ok failed ok " ] || fail "statuses after the first run: $(statuses)"
grep -q "missing.obj" "$W/batch.json" || fail "the failed job's error does not name its missing mesh"
# The three jobs reading high.ply share one load of it, and bake the bytes of a job run alone.
grep -q "1 high polys loaded and 1 scenes built for 3 jobs" "$T/out" || fail "the shared high poly and its scene were not made once: $(cat "$T/out")"
expect 0 "$MASKBAKE" bake --job "$W/jobs/ao1.json" --out "$T/solo" --quiet
for f in mask.png orm.png model.bin; do
    cmp -s "$T/solo/$f" "$W/out/ao1/$f" || fail "$f of the batch differs from the job baked alone"
done
for d in ao1 flat1 inline; do
    for f in mask.png orm.png model.gltf report.json stamp.json bake.log; do
        [ -f "$W/out/$d/$f" ] || fail "out/$d/$f not written"
    done
done
python3 - "$T/junit.xml" <<'PY' || fail "JUnit XML is not what CI reads"
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "testsuites"
suite = root.find("testsuite")
assert suite.get("tests") == "6" and suite.get("failures") == "1" and suite.get("errors") == "0", suite.attrib
cases = suite.findall("testcase")
assert len(cases) == 6 and all(float(c.get("time")) >= 0 and c.get("classname") for c in cases)
failed = [c for c in cases if c.find("failure") is not None]
assert len(failed) == 1 and failed[0].get("name") == "jobs[4]" and "missing.obj" in failed[0].find("failure").get("message")
PY

# -j 2 (one thread per job on 2 cores) bakes the bytes -j 1 (two threads) baked.
cp -r "$W/out" "$T/out-j1"
expect 1 "$MASKBAKE" batch "$W/manifest.json" -j 2 --force
[ "$(statuses)" = "ok ok ok ok failed ok " ] || fail "statuses with --force -j 2: $(statuses)"
for d in ao1 ao2 flat1 flat2 inline; do
    for f in mask.png orm.png model.bin; do
        cmp -s "$W/out/$d/$f" "$T/out-j1/$d/$f" || fail "out/$d/$f differs between -j 1 and -j 2"
    done
done

# A rerun skips every up-to-date job; the failed one is tried again.
expect 1 "$MASKBAKE" batch "$W/manifest.json" -j 2
[ "$(statuses)" = "cached cached cached cached failed cached " ] || fail "rerun statuses: $(statuses)"
cmp -s "$W/out/ao1/mask.png" "$T/out-j1/ao1/mask.png" || fail "a cached job's output changed"
cd "$W/jobs" # the stamps do not depend on the working directory
expect 1 "$MASKBAKE" batch ../manifest.json
[ "$(statuses)" = "cached cached cached cached failed cached " ] || fail "rerun from another folder: $(statuses)"
cd "$T/cwd"

# A new mtime alone changes nothing (the stamp hashes contents); an edit of low2.obj rebakes
# exactly the two jobs reading it.
touch "$W/low.obj"
expect 1 "$MASKBAKE" batch "$W/manifest.json"
[ "$(statuses)" = "cached cached cached cached failed cached " ] || fail "statuses after touch: $(statuses)"
echo "# edited" >>"$W/low2.obj"
expect 1 "$MASKBAKE" batch "$W/manifest.json" -j 2 --progress=json
[ "$(statuses)" = "cached cached ok ok failed cached " ] || fail "statuses after editing low2.obj: $(statuses)"
[ "$(grep -c '"event":"cached"' "$T/err")" = 3 ] || fail "--progress=json: not 3 cached events"
grep -q '"event":"start","job":"flat1"' "$T/err" || fail "--progress=json: no start event"

# --shard-jobs K/N: job i (0-based) runs in shard i mod N + 1; the shards cover every job once.
for k in 1 2 3; do
    want=0
    [ $k = 2 ] && want=1 # the shard holding the failing job
    expect $want "$MASKBAKE" batch "$W/manifest.json" --shard-jobs $k/3 --summary "$T/shard$k.json"
done
python3 - "$T"/shard{1,2,3}.json <<'PY' || fail "--shard-jobs did not split the jobs by index"
import json, sys
names = [[j["name"] for j in json.load(open(p))["jobs"]] for p in sys.argv[1:]]
assert names == [["ao1", "flat2"], ["ao2", "jobs[4]"], ["flat1", "jobs[5]"]], names
PY
expect 2 "$MASKBAKE" batch "$W/manifest.json" --shard-jobs 4/3

# A bad manifest is exit 3 naming the key path.
echo '{"jobs": ["jobs/ao1.json", 7]}' >"$W/bad.json"
expect 3 "$MASKBAKE" batch "$W/bad.json"
grep -q 'bad.json: jobs\[1\]' "$T/err" || fail "bad manifest message: $(cat "$T/err")"
echo '{"jobs": ["jobs/nope.json"]}' >"$W/bad.json"
expect 3 "$MASKBAKE" batch "$W/bad.json"
grep -q 'jobs\[0\].*nope.json' "$T/err" || fail "missing job file message: $(cat "$T/err")"

# SIGTERM mid-batch: the finished jobs keep their outputs and stamps, no temp file is left,
# exit 1 and batch.json says it stopped.
mb_slow_jobs "$W" ../slow/s 6
"$MASKBAKE" batch "$W/slow.json" -j 1 >"$T/slow.out" 2>&1 &
pid=$!
for _ in $(seq 600); do [ -f "$W/slow/s1/stamp.json" ] && break; sleep 0.05; done
sleep 0.3
kill -TERM $pid
rc=0
wait $pid || rc=$?
[ "$rc" = 1 ] || fail "SIGTERM: exit $rc, expected 1"
python3 -c 'import json,sys; b=json.load(open(sys.argv[1])); assert b["stopped"] and b["jobs"][0]["status"]=="ok", b' \
    "$W/batch.json" || fail "SIGTERM: batch.json does not say stopped with the first job ok"
[ -f "$W/slow/s1/mask.png" ] && [ -f "$W/slow/s1/stamp.json" ] || fail "SIGTERM: a finished job's outputs are gone"
left=$(find "$W" -name '*.tmp-*' -o -name '*#jobs*' -o -name '.maskbake-*')
[ -z "$left" ] || fail "SIGTERM left temp files: $left"
for i in 2 3 4 5 6; do
    [ ! -f "$W/slow/s$i/stamp.json" ] || [ -f "$W/slow/s$i/report.json" ] || fail "s$i: a stamp without its outputs"
done
echo "cli_batch: ok"
