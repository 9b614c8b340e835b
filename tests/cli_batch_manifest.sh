#!/usr/bin/env bash
# cli_batch_manifest.sh - `maskbake batch` checks the whole manifest before any job runs: two
# jobs writing one output folder (spelt alike or not, or through a symlink), or one inside
# another's, are exit 3 naming both, with nothing baked and no batch.json. Golden folder names
# are unique and stay inside the golden folder: an inline jobs[0] and a job file jobs_0.json
# once both compared against golden/jobs_0, and a job file "...json" against golden/.. .
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-batch-manifest
cd "$T"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.1 0.1\nvt 0.9 0.1\nvt 0.1 0.9\nf 1/1 2/2 3/3\n' >low.obj
mkdir -p jobs golden real
ln -s real linked
# job OUT : an inline job baking constants (no rays) at 16x16 into OUT.
job() { printf '{"low": "low.obj", "out": "%s", "size": 16, "outputs": ["mask"], "channels": {"metallic": 0, "ao": 1, "smoothness": 0.5}}' "$1"; }
printf '{"low": "../low.obj", "out": "../res/file", "size": 16, "outputs": ["mask"], "channels": {"metallic": 0, "ao": 1, "smoothness": 0.5}}' >jobs/a.json

# refused FRAGMENT MANIFEST-TEXT : the manifest is exit 3 with one line holding FRAGMENT, before any job ran.
refused() {
    echo "$2" >m.json
    one_line_error 3 "$1" "$MASKBAKE" batch m.json -j 2
    [ ! -e res ] && [ ! -e batch.json ] && [ -z "$(ls real)" ] || fail "a job ran before the manifest was refused: $(ls -R res real 2>&1)"
}
refused "m.json: jobs[0] and jobs[2] both write ./res/../res/x/" \
    "{\"jobs\": [$(job res/x), $(job res/y), $(job res/../res/x/)]}"
refused "m.json: jobs[0] (a) and jobs[1] both write ./res/file" \
    "{\"jobs\": [\"jobs/a.json\", $(job res/file)]}"
refused "m.json: jobs[0] and jobs[1] both write ./linked/z" "{\"jobs\": [$(job real/z), $(job linked/z)]}"
refused "m.json: jobs[1] writes ./res/x/inner, inside ./res/x, the output folder of jobs[0]" \
    "{\"jobs\": [$(job res/x), $(job res/x/inner)]}"
refused "m.json: jobs[0] writes ./res/x/inner, inside ./res/x, the output folder of jobs[1]" \
    "{\"jobs\": [$(job res/x/inner), $(job res/x)]}"
# Folders that only share a prefix of their names are apart.
echo "{\"jobs\": [$(job res/x), $(job res/x2)]}" >m.json
expect 0 "$MASKBAKE" batch m.json

# Golden names: jobs[0] -> jobs_0; the job file jobs_0.json -> jobs_0_1; "...json" -> "__";
# ".hidden.json" -> "_hidden"; a second a.json (named a#4) -> a_4.
printf '{"low": "../low.obj", "out": "../res/g%s", "size": 16, "outputs": ["mask"], "channels": {"metallic": 0, "ao": 1, "smoothness": 0.5}}' 1 >jobs/jobs_0.json
printf '{"low": "../low.obj", "out": "../res/g%s", "size": 16, "outputs": ["mask"], "channels": {"metallic": 0, "ao": 1, "smoothness": 0.5}}' 2 >jobs/...json
printf '{"low": "../low.obj", "out": "../res/g%s", "size": 16, "outputs": ["mask"], "channels": {"metallic": 0, "ao": 1, "smoothness": 0.5}}' 3 >jobs/.hidden.json
mkdir -p other
printf '{"low": "../low.obj", "out": "../res/g%s", "size": 16, "outputs": ["mask"], "channels": {"metallic": 0, "ao": 1, "smoothness": 0.5}}' 4 >other/a.json
echo "{\"jobs\": [$(job res/g0), \"jobs/jobs_0.json\", \"jobs/...json\", \"jobs/.hidden.json\", \"jobs/a.json\", \"other/a.json\"]}" >m.json
expect 0 "$MASKBAKE" batch m.json --golden golden --golden-missing ok
python3 - "$T" <<'PY' || fail "golden folders are not unique or leave golden/: $(cat batch.json)"
import json, os, sys
T = sys.argv[1]
jobs = json.load(open(T + "/batch.json"))["jobs"]
got = [os.path.relpath(j["compare"]["golden"], "golden") for j in jobs]
assert got == ["jobs_0", "jobs_0_1", "__", "_hidden", "a", "a_5"], got
assert all(os.path.realpath(T + "/golden/" + g).startswith(os.path.realpath(T + "/golden") + "/") for g in got), got
PY
echo "cli_batch_manifest: ok"
