#!/usr/bin/env bash
# Generates the fuzz seed corpus from the fixtures (mb_fuzz_seeds) and replays every target's
# share of it through replay_NAME: the seeds scripts/fuzz.sh starts from are valid inputs that
# keep every target's contract, and the generator keeps working.
set -euo pipefail
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch fuzz_seeds_replay

expect 0 "$MB_FUZZ_SEEDS" "$MB_SOURCE_DIR" "$T/corpus"
for name in $MB_FUZZ_TARGET_NAMES; do
    [ -d "$T/corpus/$name" ] || continue
    n=$(find "$T/corpus/$name" -type f | wc -l)
    [ "$n" -gt 0 ] || fail "mb_fuzz_seeds wrote no seed for $name"
    expect 0 "$MB_REPLAY_DIR/replay_$name" "$T/corpus/$name"
    grep -q "replay: $n inputs, no contract broken" "$T/out" || fail "replay_$name did not replay $n seeds"
done
echo "fuzz_seeds_replay: ok"
