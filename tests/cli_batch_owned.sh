#!/usr/bin/env bash
# cli_batch_owned.sh - a batch's own files (batch.json or --summary FILE, index.html beside it,
# --junit FILE) are committed through the output set of their folder: a file there that
# maskbake did not write (not in the folder's record, .maskbake.owned) or that a user changed
# is exit 4 naming it before any job runs, and stays byte for byte; --force replaces it. A
# batch's own earlier files, and those of an older maskbake in a folder without a record, are
# replaced without --force.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-batch-owned
mb_fixture well
cd "$T"
cat >m.json <<JSON
{"jobs": [{"low": "$W/low.obj", "high": "$W/high.ply", "out": "o", "size": 32, "samples": 2,
           "channels": {"metallic": 0}}]}
JSON

# refused WHAT FILE CMD... : CMD exits 4 with one line naming FILE, FILE keeps its bytes, no job ran
refused() {
    local what=$1 file=$2 before
    shift 2
    before=$(sha256sum <"$file")
    rm -rf o
    one_line_error 4 "$file" "$@"
    [ "$(sha256sum <"$file")" = "$before" ] || fail "$what: $file was replaced"
    [ ! -e o ] || fail "$what: a job ran although the batch could not write its files"
}

echo '{"mine": true}' >batch.json
refused "a user's batch.json" batch.json "$MASKBAKE" batch m.json
grep -q "did not write" "$T/err" || fail "the refusal does not say why: $(cat "$T/err")"
expect 0 "$MASKBAKE" batch m.json --force
python3 -c 'import json,sys; assert json.load(open("batch.json"))["jobs"][0]["status"] == "ok"' ||
    fail "--force did not replace batch.json"
grep -q "^batch .* batch.json\$" .maskbake.owned || fail "batch.json is not recorded: $(cat .maskbake.owned)"
grep -q "^batch .* index.html\$" .maskbake.owned || fail "index.html is not recorded: $(cat .maskbake.owned)"
expect 0 "$MASKBAKE" batch m.json # its own: replaced
grep -q '"cached"' batch.json || fail "the second batch.json does not say cached"

# a user's change to the batch's own file
echo " " >>batch.json
refused "a changed batch.json" batch.json "$MASKBAKE" batch m.json
grep -q "changed since" "$T/err" || fail "the refusal does not say it changed: $(cat "$T/err")"
expect 0 "$MASKBAKE" batch m.json --force

# an older maskbake's batch.json, index.html and JUnit file in a folder without a record
expect 0 "$MASKBAKE" batch m.json --junit j.xml
rm .maskbake.owned
expect 0 "$MASKBAKE" batch m.json --junit j.xml

# --junit FILE and --summary FILE of a user's, in the manifest's folder and in another
echo "<mine/>" >mine.xml
refused "a user's JUnit file" mine.xml "$MASKBAKE" batch m.json --junit mine.xml
mkdir -p elsewhere
echo mine >elsewhere/s.json
refused "a user's --summary file" elsewhere/s.json "$MASKBAKE" batch m.json --summary elsewhere/s.json
expect 0 "$MASKBAKE" batch m.json --junit mine.xml --summary elsewhere/s.json --force
grep -q "<testsuites" mine.xml || fail "--force did not replace the JUnit file"
grep -q "^batch .* s.json\$" elsewhere/.maskbake.owned || fail "--summary elsewhere: not recorded"
# a symlink where batch.json goes is not followed: refused, the target untouched
echo target >target.json
rm batch.json && ln -s target.json batch.json
rm -rf o
one_line_error 4 "batch.json" "$MASKBAKE" batch m.json
[ -L batch.json ] && [ "$(cat target.json)" = target ] || fail "the symlink at batch.json was replaced or followed"
expect 0 "$MASKBAKE" batch m.json --force
[ ! -L batch.json ] && [ "$(cat target.json)" = target ] || fail "--force followed the symlink at batch.json"
ls -A . elsewhere | grep -E '^\.maskbake-|\.tmp-' && fail "a staging folder or temporary was left"
echo "cli_batch_owned: ok"
