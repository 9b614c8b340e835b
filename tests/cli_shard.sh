#!/usr/bin/env bash
# cli_shard.sh - `bake --shard K/N` + `merge` give the unsharded bake's files bit for bit
# (mask.png, orm.png, normal.png bytes; ao/coverage/miss.exr pixels), padding included, for
# N = 1, 2, 3 and 7 and infinite padding, with report.json's counts summed; merge refuses
# parts that do not belong together; the GNU parallel recipe runs on local slots (-S :) and the
# Slurm script's dry run prints the commands it would submit.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_shard

D="$MB_SOURCE_DIR/fixtures/demo"
ARGS=(--low "$D/low.obj" --high "$D/high.ply" --size 80x64 --samples 8 --tile-size 16 --seed 5
      --smoothness normal-variance --detail-mask cavity --metallic 0 --channels-exr --quiet)

same_outputs() { # A B what
  for f in mask.png orm.png normal.png; do
    cmp -s "$1/$f" "$2/$f" || fail "$3: $f differs from the unsharded bake's"
  done
  for f in ao.exr coverage.exr miss.exr; do
    idiff -fail 0 -failpercent 0 -warn 0 "$1/$f" "$2/$f" >/dev/null || fail "$3: $f pixels differ"
  done
  python3 - "$1/report.json" "$2/report.json" <<'PY' || fail "$3: report.json counts are not the whole's"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for k in ("texels", "covered_texels", "miss_texels", "overlap_texels", "rays"):
    assert a[k] == b[k], (k, a[k], b[k])
assert [(p["name"], p["rays"], p["texels"]) for p in a["passes"]] == \
       [(p["name"], p["rays"], p["texels"]) for p in b["passes"]], (a["passes"], b["passes"])
assert a["options"] == b["options"], (a["options"], b["options"])
PY
}

shard_and_merge() { # N tag [extra bake args]
  local n=$1 tag=$2; shift 2
  local list=()
  for k in $(seq 1 "$n"); do
    expect 0 "$MASKBAKE" bake "${ARGS[@]}" "$@" --shard "$k/$n" --out "$T/parts-$tag" --threads $((k % 2 + 1))
    list+=("$T/parts-$tag/part-$k-of-$n.exr")
  done
  [ ! -e "$T/parts-$tag/mask.png" ] || fail "a shard wrote the final outputs"
  expect 0 "$MASKBAKE" merge "${list[@]}" --out "$T/merged-$tag" --quiet
}

expect 0 "$MASKBAKE" bake "${ARGS[@]}" --out "$T/whole" --threads 2
for n in 1 2 3 7; do
  shard_and_merge "$n" "n$n"
  same_outputs "$T/whole" "$T/merged-n$n" "N=$n"
done
expect 0 "$MASKBAKE" bake "${ARGS[@]}" --padding inf --out "$T/whole-inf"
shard_and_merge 3 inf --padding inf
same_outputs "$T/whole-inf" "$T/merged-inf" "N=3, --padding inf"

# A part is not the whole: its counts are its own share.
python3 - "$T/parts-n3/part-2-of-3.json" "$T/whole/report.json" <<'PY' || fail "a part's counts"
import json, sys
p, w = (json.load(open(f)) for f in sys.argv[1:])
c = p["counts"]
assert p["shard"] == 2 and p["shards"] == 3 and c["tiles_total"] == "20" and c["tiles_baked"] == "7", c
assert 0 < int(c["covered_texels"]) < w["covered_texels"], (c["covered_texels"], w["covered_texels"])
PY

# Parts that do not belong together.
P="$T/parts-n3"
expect 3 "$MASKBAKE" merge "$P/part-1-of-3.json" "$P/part-2-of-3.json" --out "$T/bad"
grep -q "shard 3 of 3 is missing" "$T/err" || fail "missing shard not named: $(cat "$T/err")"
expect 3 "$MASKBAKE" merge "$P/part-1-of-3.json" "$P/part-1-of-3.json" "$P/part-2-of-3.json" --out "$T/bad"
grep -q "given twice" "$T/err" || fail "duplicate shard not named"
expect 0 "$MASKBAKE" bake "${ARGS[@]}" --seed 6 --shard 3/3 --out "$T/other"
expect 3 "$MASKBAKE" merge "$P/part-1-of-3.json" "$P/part-2-of-3.json" "$T/other/part-3-of-3.json" --out "$T/bad"
grep -q "other options" "$T/err" || fail "options mismatch not named"
expect 3 "$MASKBAKE" merge "$P/part-1-of-3.json" "$T/parts-n2/part-2-of-2.json" --out "$T/bad"
expect 3 "$MASKBAKE" merge "$T/nope.json" --out "$T/bad"
[ ! -e "$T/bad" ] || fail "a refused merge wrote $T/bad"
expect 2 "$MASKBAKE" bake "${ARGS[@]}" --shard 4/3 --out "$T/bad"
expect 2 "$MASKBAKE" bake "${ARGS[@]}" --shard 0/3 --out "$T/bad"
expect 2 "$MASKBAKE" merge "$P/part-1-of-3.json"

# The GNU parallel recipe with local slots.
if command -v parallel >/dev/null; then
  (cd "$T" && MASKBAKE="$MASKBAKE" expect 0 bash "$MB_SOURCE_DIR/scripts/parallel-bake.sh" -n 3 -S 2/: \
      --parts "$T/parts-par" --out "$T/merged-par" -- "${ARGS[@]}")
  same_outputs "$T/whole" "$T/merged-par" "parallel -S 2/:"
else
  fail "GNU parallel is not installed (scripts/setup.sh installs it)"
fi

# The Slurm script's dry run: one array of N tasks, each task's shard, then the dependent merge.
MASKBAKE=mb expect 0 bash "$MB_SOURCE_DIR/scripts/slurm-bake.sh" --dry-run -n 3 --parts p --out o \
    -- --low "my low.obj" --size 64
python3 - "$T/out" <<'PY' || fail "slurm dry run: $(cat "$T/out")"
import sys
lines = open(sys.argv[1]).read().splitlines()
assert len(lines) == 6, lines
assert lines[0].startswith("sbatch --parsable --array=1-3 "), lines[0]
assert "--task --parts p -- --low my\\ low.obj --size 64" in lines[0], lines[0]
for k in (1, 2, 3):
    assert lines[k] == f"task {k}: mb bake --low my\\ low.obj --size 64 --out p --quiet --shard {k}/3 ", lines[k]
assert "--dependency=afterok:JOBID" in lines[4] and "SLURM_ARRAY_TASK_COUNT=3" in lines[4], lines[4]
assert lines[5] == "merge: mb merge p/part-1-of-3.json p/part-2-of-3.json p/part-3-of-3.json --out o --quiet ", lines[5]
PY
# Inside an array task the script bakes its shard.
(cd "$T" && SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=2 MASKBAKE="$MASKBAKE" \
    expect 0 bash "$MB_SOURCE_DIR/scripts/slurm-bake.sh" --task --parts "$T/parts-slurm" -- "${ARGS[@]}")
[ -s "$T/parts-slurm/part-2-of-2.exr" ] || fail "the array task wrote no part"

echo "cli_shard: ok"
