#!/usr/bin/env bash
# cli_empty_bake.sh - a bake with nothing to bake onto fails (exit 1, one line naming the low
# poly's UV bounds) and writes no output folder: a low poly whose UVs are all one point, one
# whose UV triangles all lie on one line, and one whose only triangle covers no texel inside
# the UV square (--uv-wrap clip). Each once exited 0 with "0 of 1024 texels covered".
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-empty-bake
cd "$T"
quad="v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0"
printf '%s\nvt 0.5 0.5\nf 1/1 2/1 3/1\nf 1/1 3/1 4/1\n' "$quad" >point.obj
printf '%s\nvt 0.25 0.25\nvt 0.5 0.5\nvt 0.75 0.75\nf 1/1 2/2 3/3\nf 1/1 3/3 4/2\n' "$quad" >line.obj
printf '%s\nvt 1.5 1.5\nvt 1.6 1.5\nvt 1.5 1.6\nf 1/1 2/2 3/3\n' "$quad" >outside.obj
printf '%s\nvt 0.1 0.1\nvt 0.9 0.1\nvt 0.1 0.9\nf 1/1 2/2 3/3\n' "$quad" >good.obj

bake() { "$MASKBAKE" bake --low "$1" --out "$T/o" --size 32 --metallic 0 --ao 1 --smoothness 0.5 --outputs mask "${@:2}"; }
for f in point line; do
    one_line_error 1 "$f.obj: all 2 of its UV triangles (set 0) have zero area" bake $f.obj
    [ ! -e "$T/o" ] || fail "$f: an output folder was made"
done
grep -qF "[0.25 0.25]..[0.75 0.75]" "$T/err" || fail "the UV bounds are not named: $(cat "$T/err")"
expect 1 bake outside.obj --uv-wrap clip
grep -q "outside.obj: 0 of the 1024 texels covered: its UVs (set 0) span \[1.5 " "$T/err" ||
    fail "no texel covered, but the message is not the UVs': $(cat "$T/err")"
[ ! -e "$T/o" ] || fail "outside: an output folder was made"
# The same triangle wraps into its tile by default and bakes; so does a plain one.
expect 0 bake outside.obj --quiet
rm -rf "$T/o"
expect 0 bake good.obj --quiet
# In a batch the job fails with the same line in batch.json.
echo '{"jobs": [{"low": "point.obj", "out": "bo", "size": 32, "channels": {"metallic": 0, "ao": 1, "smoothness": 0.5}, "outputs": ["mask"]}]}' >m.json
expect 1 "$MASKBAKE" batch m.json
python3 -c 'import json,sys; e=json.load(open("batch.json"))["jobs"][0]["error"]; assert "have zero area" in e, e' ||
    fail "batch.json lacks the job's error"
echo "cli_empty_bake: ok"
