#!/usr/bin/env bash
# cli_batch_fullfs.sh - a batch whose output folders sit on a full disk (a small tmpfs, filled)
# records each job's one-line error in batch.json, naming the file and ENOSPC, although the
# job's bake.log on that disk cannot hold it (batch.json once said only "failed"). Skipped
# (exit 77) where the machine does not permit a tmpfs mount.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-batch-fullfs
M="$T/mnt"
mb_small_tmpfs "$M" 512k || { echo "cli_batch_fullfs: tmpfs mount not permitted here"; exit 77; }
cd "$T"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.1 0.1\nvt 0.9 0.1\nvt 0.1 0.9\nf 1/1 2/2 3/3\n' >low.obj
job() { printf '{"low": "low.obj", "out": "%s", "size": 64, "outputs": ["mask"], "channels": {"metallic": 0, "ao": 1, "smoothness": 0.5}}' "$1"; }
echo "{\"jobs\": [$(job mnt/a), $(job mnt/b)]}" >m.json
mkdir "$M/a" "$M/b"
mb_fill "$M"
expect 1 "$MASKBAKE" batch m.json -j 2
python3 - <<'PY' || fail "batch.json lost the jobs' errors: $(cat batch.json)"
import json
for j in json.load(open("batch.json"))["jobs"]:
    assert j["status"] == "failed" and "No space left on device" in j["error"] and "mnt/" in j["error"], j
PY
left=$(find "$M" -name '.maskbake-*' -o -name '*.tmp-*')
[ -z "$left" ] || fail "staging or temporary files left on the full disk: $left"
echo "cli_batch_fullfs: ok"
