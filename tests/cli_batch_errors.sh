#!/usr/bin/env bash
# cli_batch_errors.sh - a batch job never touches a user's bake.log and a closed pipe stops a
# bake or a batch cleanly:
# - OUT/bake.log that maskbake did not write (a file, or a symlink so named) refuses the job
#   without --force and stays byte for byte, also when the job would be refused anyway; a log
#   a job wrote is replaced without --force; --force replaces a user's (a symlink itself, never
#   its target). They were once truncated.
# - SIGPIPE on stderr (`bake --progress json 2>&1 | head -1`) or stdout (`batch | head -1`)
#   ends the run as SIGTERM does: exit 1, no staging folder, a batch's batch.json written with
#   "stopped". It once killed the process, leaving its staging folder and no batch.json.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-batch-errors
mb_fixture well
cd "$T"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.1 0.1\nvt 0.9 0.1\nvt 0.1 0.9\nf 1/1 2/2 3/3\n' >low.obj
# manifest FILE SEED OUT... : a manifest of constant-channel jobs (no rays) at 16x16, one per OUT.
manifest() {
    local file=$1 seed=$2 list="" o
    shift 2
    for o in "$@"; do
        list="$list${list:+, }{\"low\": \"low.obj\", \"out\": \"$o\", \"size\": 16, \"seed\": $seed, \"outputs\": [\"mask\"], \"channels\": {\"metallic\": 0, \"ao\": 1, \"smoothness\": 0.5}}"
    done
    echo "{\"jobs\": [$list]}" >"$file"
}
error_of() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["jobs"][int(sys.argv[2])]["error"] or "")' batch.json "$1"; }

# A user's bake.log, a symlink named so, and a user's log next to a user's mask.png.
mkdir -p file link both
echo "my notes" >file/bake.log
echo "precious" >target.txt
ln -s ../target.txt link/bake.log
echo "my notes" >both/bake.log
echo "not a png" >both/mask.png
manifest m.json 1 file link both
expect 1 "$MASKBAKE" batch m.json
for i in 0 1 2; do
    error_of $i | grep -q "bake.log: exists and is not a log maskbake wrote" || fail "job $i: error is '$(error_of $i)'"
done
[ "$(cat file/bake.log)" = "my notes" ] && [ "$(cat both/bake.log)" = "my notes" ] || fail "a user's bake.log changed"
[ -L link/bake.log ] && [ "$(cat target.txt)" = "precious" ] || fail "the symlink or its target changed"
[ "$(cat both/mask.png)" = "not a png" ] || fail "a refused job wrote its outputs"
# --force replaces them (the symlink, not its target).
expect 0 "$MASKBAKE" batch m.json --force
for d in file link both; do
    [ -f $d/bake.log ] && [ ! -L $d/bake.log ] && [ -f $d/mask.png ] || fail "$d: --force did not bake with a log of its own"
done
[ "$(cat target.txt)" = "precious" ] || fail "--force wrote through the symlink"
# A log a job wrote is the batch's to replace; a log holding a job's error line too.
echo "maskbake bake: an earlier job's error" >>file/bake.log
manifest m.json 2 file link both
expect 0 "$MASKBAKE" batch m.json

# SIGPIPE on stderr: a bake whose progress reader went away stops, leaving nothing behind.
set +e
"$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --out "$T/piped" --size 128 --samples 16 --metallic 0 \
    --progress json 2>&1 | head -1 >/dev/null
rc=${PIPESTATUS[0]}
set -e
[ "$rc" = 1 ] || fail "bake | head -1: exit $rc, expected 1 as for SIGTERM"
[ ! -e "$T/piped" ] || fail "bake | head -1 left its folder: $(ls -a "$T/piped")"

# SIGPIPE on stdout: a batch whose reader went away after the first job's line stops there.
rm -f batch.json
manifest m.json 3 p1 p2 p3 p4
set +e
"$MASKBAKE" batch m.json -j 1 | head -1 >/dev/null
rc=${PIPESTATUS[0]}
set -e
[ "$rc" = 1 ] || fail "batch | head -1: exit $rc, expected 1"
python3 -c 'import json; b=json.load(open("batch.json")); assert b["stopped"] and b["jobs"][0]["status"]=="ok" and b["jobs"][3]["status"]=="failed", b' ||
    fail "batch | head -1: batch.json does not say stopped"
# SIGPIPE on stderr mid-bake (--progress=json): the running job is cancelled and cleaned up.
S="$T/slow"
mkdir -p "$S/jobs"
cp "$W/low.obj" "$W/high.ply" "$S/"
mb_slow_jobs "$S" ../out/s 2
cd "$S"
set +e
"$MASKBAKE" batch slow.json --progress=json 2>&1 >/dev/null | head -1 >/dev/null
rc=${PIPESTATUS[0]}
set -e
[ "$rc" = 1 ] || fail "batch --progress=json 2>&1 | head -1: exit $rc, expected 1"
python3 -c 'import json; b=json.load(open("batch.json")); assert b["stopped"] and b["jobs"][0]["error"].startswith("stopped by signal 13"), b' ||
    fail "batch --progress=json | head -1: batch.json does not say stopped by SIGPIPE: $(cat batch.json)"
left=$(find "$T" -name '.maskbake-*' -o -name '*.tmp-*' -o -name '*#jobs*')
[ -z "$left" ] || fail "SIGPIPE left staging or temporary files: $left"
echo "cli_batch_errors: ok"
