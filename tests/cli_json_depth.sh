#!/usr/bin/env bash
# cli_json_depth.sh - JSON that nests deeper than maskbake reads (2048 levels, jansson's own
# limit): a glTF or GLB nesting 70,000 deep is exit 3 with one line in info, plan and bake
# (it once overflowed the stack of info and plan), and so are a job file, a manifest, a
# shard part, and a stamp.json or report.json of an output folder nesting 3,000 deep (once
# read as "no match": a silent rebake that then failed on the stamp it could not replace).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-json-depth
mb_fixture well
cd "$T"

python3 - "$T" <<'PY'
import json, struct, sys
T = sys.argv[1]
deep = lambda d: "[" * d + "]" * d
# A valid triangle's glTF with a 70,000-deep "extras": the nesting, not the mesh, is the fault.
doc = '{"asset": {"version": "2.0"}, "extras": %s}' % deep(70000)
open(T + "/deep.gltf", "w").write(doc)
j = doc.encode() + b" " * (-len(doc) % 4)
body = struct.pack("<II", len(j), 0x4E4F534A) + j
open(T + "/deep.glb", "wb").write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
# Nesting inside a string is text, not depth: this one is only invalid (no meshes).
open(T + "/brackets.gltf", "w").write('{"asset": {"version": "2.0", "generator": "%s"}}' % ("[{" * 5000))
open(T + "/deep-job.json", "w").write('{"low": "low.obj", "extras": %s}' % deep(3000))
open(T + "/deep-manifest.json", "w").write('{"jobs": %s}' % deep(3000))
PY

for f in deep.gltf deep.glb; do
    one_line_error 3 "$f: cannot parse" "$MASKBAKE" info "$f"
    grep -q "deeper than 2048 levels" "$T/err" || fail "info $f: the nesting is not named: $(cat "$T/err")"
    one_line_error 3 "$f: cannot parse" "$MASKBAKE" plan --low "$f"
    one_line_error 3 "$f" "$MASKBAKE" bake --low "$f" --out "$T/o" --size 32 --metallic 0 --ao 1 --smoothness 0.5 --outputs mask
    [ ! -e "$T/o" ] || fail "bake $f: made an output folder"
done
expect 3 "$MASKBAKE" info brackets.gltf
! grep -q "deeper than" "$T/err" || fail "brackets inside a string counted as nesting: $(cat "$T/err")"

one_line_error 3 "deep-job.json" "$MASKBAKE" bake --job deep-job.json --out "$T/o"
grep -q "depth" "$T/err" || fail "job: the nesting is not named: $(cat "$T/err")"
one_line_error 3 "deep-job.json" "$MASKBAKE" plan --job deep-job.json
one_line_error 3 "deep-manifest.json" "$MASKBAKE" batch deep-manifest.json
grep -q "depth" "$T/err" || fail "manifest: the nesting is not named: $(cat "$T/err")"

# A shard part's JSON.
"$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --out sh --size 32 --samples 2 --metallic 0 --shard 1/2 --quiet
"$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --out sh --size 32 --samples 2 --metallic 0 --shard 2/2 --quiet
python3 - sh/part-1-of-2.json <<'PY'
import sys
text = open(sys.argv[1]).read().rstrip()
open(sys.argv[1], "w").write(text[:-1] + ', "extras": ' + "[" * 3000 + "]" * 3000 + "}")
PY
one_line_error 3 "part-1-of-2.json" "$MASKBAKE" merge sh/part-1-of-2.json sh/part-2-of-2.json --out "$T/m"
grep -q "depth" "$T/err" || fail "part: the nesting is not named: $(cat "$T/err")"

# A folder's stamp.json and report.json: maskbake's own files, read by --skip-unchanged and a
# batch's cache. Nested too deep, they are exit 3 naming the file, nothing baked or replaced.
nest() { # nest FILE: FILE's last "}" gets a 3,000-deep "extras" before it
    python3 - "$1" <<'PY'
import sys
text = open(sys.argv[1]).read().rstrip()
open(sys.argv[1], "w").write(text[:-1] + ', "extras": ' + "[" * 3000 + "]" * 3000 + "}")
PY
}
BAKE=("$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --samples 2 --metallic 0 --skip-unchanged)
echo "{\"jobs\": [{\"low\": \"$W/low.obj\", \"high\": \"$W/high.ply\", \"out\": \"$T/bt\", \"size\": 32," \
     "\"samples\": 2, \"channels\": {\"metallic\": 0}}]}" >"$T/stm.json"
digest() { (cd "$1" && sha256sum -- * | sha256sum); }
for name in stamp.json report.json; do
    rm -rf "$T/st" "$T/bt"
    "${BAKE[@]}" --out "$T/st" --quiet 2>/dev/null
    "$MASKBAKE" batch "$T/stm.json" >/dev/null
    nest "$T/st/$name"
    nest "$T/bt/$name"
    st=$(digest "$T/st")
    bt=$(digest "$T/bt")
    one_line_error 3 "st/$name" "${BAKE[@]}" --out "$T/st"
    grep -q "depth" "$T/err" || fail "$name: the nesting is not named: $(cat "$T/err")"
    [ "$(digest "$T/st")" = "$st" ] || fail "$name: the folder changed"
    # A batch job of such a folder fails with that line (batch.json's error), the batch exits 1.
    expect 1 "$MASKBAKE" batch "$T/stm.json"
    python3 - "$T/batch.json" "$name" <<'PY' || fail "batch: the job's error does not name the deep $name"
import json, sys
job = json.load(open(sys.argv[1]))["jobs"][0]
assert job["status"] == "failed" and sys.argv[2] in job["error"] and "depth" in job["error"], job
PY
    [ "$(digest "$T/bt")" = "$bt" ] || fail "batch, $name: the folder changed"
done
echo "cli_json_depth: ok"
