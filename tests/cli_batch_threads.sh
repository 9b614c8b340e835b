#!/usr/bin/env bash
# cli_batch_threads.sh - `maskbake batch` runs its jobs as threads of one process: each job's
# messages land in its own OUT/bake.log and not on the batch's stderr; with --progress=json
# every line is whole JSON, progress ticks carry their job's name; the floor is part of the
# scene key (one load, two scenes) and a floor job bakes the bytes of the job alone; a plain
# `maskbake bake --job` writes the stamp a batch then finds cached, and --skip-unchanged skips
# it until an input changes.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_batch_threads
W="$T/m"
mkdir -p "$W/jobs"
cp "$MB_SOURCE_DIR/fixtures/well/low.obj" "$MB_SOURCE_DIR/fixtures/well/high.ply" "$W/"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n' >"$W/broken.ply"

# job NAME HIGH SIZE [EXTRA] : an AO job file of the well onto its low poly.
job() {
    cat >"$W/jobs/$1.json" <<JSON
{"low": "../low.obj", "high": "../$2", "out": "../out/$1", "size": $3, "samples": 16, "seed": 5,
 "channels": {"metallic": 0}, "outputs": ["mask", "orm"]${4:+, $4}}
JSON
}
job plain high.ply 96
job floored high.ply 96 '"floor": true'
job big high.ply 128
job bad broken.ply 64
echo '{"jobs": ["jobs/plain.json", "jobs/floored.json", "jobs/big.json", "jobs/bad.json"]}' >"$W/manifest.json"

expect 1 "$MASKBAKE" batch "$W/manifest.json" -j 2 --progress=json
grep -q "1 high polys loaded and 2 scenes built for 3 jobs" "$T/out" ||
    fail "the floor did not make a second scene of the one mesh: $(cat "$T/out")"
# The failing job's error is in its own log and batch.json, not among the batch's lines.
grep -q 'broken.ply' "$W/out/bad/bake.log" || fail "out/bad/bake.log does not hold the job's error"
python3 - "$T/err" "$W/batch.json" <<'PY' || fail "--progress=json lines are not whole JSON tagged with their job"
import json, sys
lines = open(sys.argv[1]).read().splitlines()
events = [json.loads(l) for l in lines]          # every line whole: none interleaved
assert all("event" in e and "job" in e for e in events), [e for e in events if "event" not in e][:3]
assert not any("broken.ply" in l and '"failed"' not in l for l in lines), "a job's message leaked to stderr"
jobs = {"plain", "floored", "big", "bad"}
for j in jobs:
    kinds = [e["event"] for e in events if e["job"] == j]
    assert kinds[0] == "start" and kinds[-1] == ("failed" if j == "bad" else "done"), (j, kinds)
for j in jobs - {"bad"}:
    ticks = [e for e in events if e["job"] == j and e["event"] == "progress"]
    stages = {e["stage"] for e in ticks}
    assert "bake" in stages and all(0 <= e["fraction"] <= 1 for e in ticks), (j, stages)
    assert any(e["stage"] == "bake" and e["fraction"] == 1 for e in ticks), j
status = {j["name"]: j["status"] for j in json.load(open(sys.argv[2]))["jobs"]}
assert status == {"plain": "ok", "floored": "ok", "big": "ok", "bad": "failed"}, status
PY

# The floor job (and the others) bake the bytes of the job alone, which builds its own scene.
for j in floored big; do
    expect 0 "$MASKBAKE" bake --job "$W/jobs/$j.json" --out "$T/alone-$j" --quiet
    for f in mask.png orm.png; do
        cmp -s "$T/alone-$j/$f" "$W/out/$j/$f" || fail "$j: $f of the batch differs from the job baked alone"
    done
done
cmp -s "$T/alone-floored/mask.png" "$T/alone-big/mask.png" && fail "the floor and size made no difference"

# A plain bake writes the stamp a batch job writes: the batch then finds it cached.
job solo high.ply 64
echo '{"jobs": ["jobs/solo.json"]}' >"$W/solo.json"
expect 0 "$MASKBAKE" bake --job "$W/jobs/solo.json" --quiet
[ -f "$W/out/solo/stamp.json" ] || fail "a plain bake wrote no stamp.json"
expect 0 "$MASKBAKE" batch "$W/solo.json" --progress=json
grep -q '"event":"cached","job":"solo"' "$T/err" || fail "the batch did not find the plain bake's stamp: $(cat "$T/err")"
# --skip-unchanged: nothing rewritten while the stamp matches; other settings or an edited input
# bake again.
md5=$(md5sum <"$W/out/solo/report.json")
expect 0 "$MASKBAKE" bake --job "$W/jobs/solo.json" --skip-unchanged
grep -q 'up to date' "$T/out" || fail "--skip-unchanged did not say the bake is up to date"
[ "$(md5sum <"$W/out/solo/report.json")" = "$md5" ] || fail "--skip-unchanged rewrote report.json"
expect 0 "$MASKBAKE" bake --job "$W/jobs/solo.json" --samples 32 --skip-unchanged --quiet
[ "$(md5sum <"$W/out/solo/report.json")" != "$md5" ] || fail "another --samples was skipped as unchanged"
md5=$(md5sum <"$W/out/solo/report.json")
expect 0 "$MASKBAKE" bake --job "$W/jobs/solo.json" --samples 32 --skip-unchanged
grep -q 'up to date' "$T/out" || fail "--skip-unchanged with the same flags did not skip"
echo "# edited" >>"$W/low.obj"
expect 0 "$MASKBAKE" bake --job "$W/jobs/solo.json" --samples 32 --skip-unchanged --quiet
[ "$(md5sum <"$W/out/solo/report.json")" != "$md5" ] || fail "an edited input was skipped as unchanged"
# A shard's part is not the outputs: it gets no stamp.
expect 0 "$MASKBAKE" bake --job "$W/jobs/solo.json" --out "$T/part" --shard 1/2 --quiet
[ ! -e "$T/part/stamp.json" ] || fail "a shard part wrote a stamp"
# SIGINT with two jobs baking at once (-j 2, --force over a finished batch): both bakes are
# cancelled, their staging folders removed, and their folders keep the previous outputs and
# stamps byte for byte; exit 1 with batch.json saying stopped.
mb_slow_jobs "$W" ../out/slow 4
expect 0 "$MASKBAKE" batch "$W/slow.json" -j 2
(cd "$W/out" && md5sum slow*/mask.png slow*/stamp.json slow*/report.json) >"$T/before.md5"
"$MASKBAKE" batch "$W/slow.json" -j 2 --force --progress=json >"$T/int.out" 2>"$T/int.err" &
pid=$!
# Until both first jobs report baking progress.
for _ in $(seq 600); do
    [ "$(grep -c '"event":"progress","job":"slow[12]","stage":"bake"' "$T/int.err")" -ge 2 ] &&
        grep -q '"job":"slow1","stage":"bake"' "$T/int.err" && grep -q '"job":"slow2","stage":"bake"' "$T/int.err" && break
    sleep 0.05
done
kill -INT $pid
rc=0
wait $pid || rc=$?
[ "$rc" = 1 ] || fail "SIGINT: exit $rc, expected 1"
python3 - "$W/batch.json" <<'PY' || fail "SIGINT: batch.json does not say stopped with the running jobs stopped"
import json, sys
b = json.load(open(sys.argv[1]))
assert b["stopped"], b
status = {j["name"]: (j["status"], j["error"]) for j in b["jobs"]}
stopped = [n for n, (s, e) in status.items() if s == "failed" and e and e.startswith("stopped by signal 2")]
assert len(stopped) >= 1 and all(s in ("ok", "failed") for s, _ in status.values()), status
PY
left=$(find "$W" -name '*.tmp-*' -o -name '.maskbake-*')
[ -z "$left" ] || fail "SIGINT left temp files: $left"
(cd "$W/out" && md5sum -c --quiet "$T/before.md5") || fail "SIGINT: a stopped job's previous outputs or stamp changed"
echo "cli_batch_threads: ok"
