#!/usr/bin/env bash
# cli_plan.sh - `maskbake plan` over the eight example jobs: the passes each needs, exactly
# (as text and as JSON), and the bake of the same job runs exactly those, with no scene and no
# ray for what no output's source reads; plan bakes and writes nothing.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_plan
mb_job_fixtures

# job : the passes its outputs' sources need, in plan order.
JOBS=(
    "well-ao:projection ao"
    "constants:"
    "custom-outputs:projection ao"
    "low-material:low-material"
    "vertex-color:projection vertex-color"
    "curvature:projection curvature"
    "normal:projection normal"
    "derived:projection footprint ao normal normal-variance curvature material"
)
for entry in "${JOBS[@]}"; do
    job=${entry%%:*}
    want=${entry#*:}
    expect 0 "$MASKBAKE" plan --job "$J/$job.json" --json
    cp "$T/out" "$T/$job.plan.json"
    expect 0 "$MASKBAKE" plan --job "$J/$job.json"
    cp "$T/out" "$T/$job.plan.txt"
    expect 0 "$MASKBAKE" bake --job "$J/$job.json" --out "$T/out-$job" --quiet
    python3 - "$T/$job.plan.json" "$T/$job.plan.txt" "$T/out-$job/report.json" "$want" <<'PY' || fail "$job"
import json, sys
plan = json.load(open(sys.argv[1]))
text = open(sys.argv[2]).read()
report = json.load(open(sys.argv[3]))
want = sys.argv[4].split()
names = [p["name"] for p in plan["passes"]]
assert names == want, ("plan", names, want)
# The text form lists the same passes, one a line, with their rays.
lines = [l.split()[0] for l in text.splitlines()[3:] if l and not l.startswith(("total", "the ", "no "))]
assert lines == want, ("text", lines, want)
# The bake ran exactly the planned passes; those that read nothing of the high poly built no scene.
ran = [p["name"] for p in report["passes"]]
assert ran == want, ("bake", ran, want)
assert plan["needs_high"] == any(p["reads_high"] for p in plan["passes"])
if not plan["needs_high"]:
    assert report["inputs"]["high"] is None, report["inputs"]
    assert report["seconds"]["scene_build"] == 0, report["seconds"]
    assert report["rays"] == {"projection": 0, "ao": 0, "thickness": 0}, report["rays"]
if "ao" not in want:
    assert report["rays"]["ao"] == 0, report["rays"]
# Every pass's rays stay within its estimate (the well and the planes are fully hit: equal).
for p, q in zip(plan["passes"], report["passes"]):
    assert q["rays"] == p["estimated_rays"], (p, q)
    assert p["traces_rays"] == (p["estimated_rays"] > 0), p
assert plan["estimated_rays"] == sum(p["estimated_rays"] for p in plan["passes"])
assert plan["estimated_rays"] == report["rays"]["projection"] + report["rays"]["ao"], (plan, report["rays"])
# Each pass names the output channels that need it.
for p in plan["passes"]:
    assert p["needed_by"], p
    for slot in p["needed_by"]:
        f, c = slot.split(":")
        assert f in plan["outputs"] and c and set(c) <= set("RGBA"), slot
PY
done

# Which channels need which pass, as the text says it (the derived job).
grep -Eq "^ao +16,384  mask.png:G orm.png:R$" "$T/derived.plan.txt" || fail "derived ao line: $(cat "$T/derived.plan.txt")"
# normal-variance reads the footprint (16 positions a covered texel, the first of the 1024 a
# texel that spreads takes): the rays are the footprint's.
grep -Eq "^footprint +16,384  mask.png:A orm.png:G$" "$T/derived.plan.txt" || fail "derived footprint line"
grep -q "footprint 16 (1024 where they spread)" "$T/derived.plan.txt" || fail "derived header: $(head -1 "$T/derived.plan.txt")"
grep -Eq "^normal-variance +0  mask.png:A orm.png:G$" "$T/derived.plan.txt" || fail "derived normal-variance line"
grep -Eq "^material +0  mask.png:RA orm.png:GB detail.png:R$" "$T/derived.plan.txt" || fail "derived material line"
grep -q "no high poly is loaded" "$T/low-material.plan.txt" || fail "low-material plan: $(cat "$T/low-material.plan.txt")"
grep -q "^no pass" "$T/constants.plan.txt" || fail "constants plan: $(cat "$T/constants.plan.txt")"

# The plan follows the flags over a job, and without --low counts every texel as covered.
expect 0 "$MASKBAKE" plan --size 64x32 --samples 8 --outputs mask --json
python3 - "$T/out" <<'PY' || fail "plan without a low poly"
import json, sys
p = json.load(open(sys.argv[1]))
assert p["low"] is None and p["width"] == 64 and p["height"] == 32
assert [x["name"] for x in p["passes"]] == ["projection", "ao"], p["passes"]
assert p["passes"][1]["estimated_rays"] == 64 * 32 * 8, p["passes"]
assert p["outputs"] == ["mask.png"], p["outputs"]
PY
expect 0 "$MASKBAKE" plan --job "$J/well-ao.json" --ao 1 --json
python3 -c "import json,sys; p=json.load(open(sys.argv[1])); assert p['passes']==[] and not p['needs_high'], p" "$T/out" ||
    fail "--ao 1 over the job still plans passes"

# Plan bakes and writes nothing, needs no high poly, and checks what it is given.
expect 0 "$MASKBAKE" plan --job "$J/well-ao.json" --out "$T/never"
[ ! -e "$T/never" ] || fail "plan created its --out"
expect 3 "$MASKBAKE" plan --job "$J/well-ao.json" --high "$T/absent.ply"
grep -qF -- "--high: $T/absent.ply: cannot read" "$T/err" || fail "plan's missing input: $(cat "$T/err")"
expect 2 "$MASKBAKE" plan --smoothness "normal-varience"
grep -qF "did you mean 'normal-variance'?" "$T/err" || fail "plan's source error: $(cat "$T/err")"
expect 2 "$MASKBAKE" plan --quiet
grep -qF "unknown option '--quiet'" "$T/err" || fail "plan accepted a bake-only flag: $(cat "$T/err")"
expect 0 "$MASKBAKE" plan --help
grep -q -- "--json" "$T/out" && grep -q -- "--job" "$T/out" || fail "plan --help: $(cat "$T/out")"
expect 0 "$MASKBAKE" --help
grep -q "^  plan " "$T/out" || fail "maskbake --help does not list plan"

mb_finish
echo "cli_plan: ok"
