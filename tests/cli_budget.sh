#!/usr/bin/env bash
# cli_budget.sh - `maskbake bake` refuses sizes it cannot take: --size 0 and --size 1000000 are
# usage errors (exit 2); a size whose buffers cannot fit under the address-space limit (ulimit -v)
# is exit 1 with "needs about X GiB, Y GiB available", before the high poly is read and with no
# output written; a small bake under the same limit still runs.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_budget

mb_fixture well
B=(bake --low "$W/low.obj" --high "$W/high.ply" --samples 4 --quiet)

for size in 0 1000000 0x64 64x0 -5; do
    expect 2 "$MASKBAKE" "${B[@]}" --size "$size" --out "$T/o"
    grep -q -- "--size" "$T/err" || fail "--size $size: message does not name --size: $(cat "$T/err")"
    [ "$(wc -l <"$T/err")" -eq 1 ] || fail "--size $size: not one line: $(cat "$T/err")"
done
# 65536^2 parses but is over 2^31 texels
expect 2 "$MASKBAKE" "${B[@]}" --size 65536 --out "$T/o"
grep -q "texels" "$T/err" || fail "--size 65536: $(cat "$T/err")"

# AddressSanitizer (scripts/sanitize.sh sets ASAN_OPTIONS) reserves terabytes of address space:
# no binary of that build starts under an address-space limit.
if [ -n "${ASAN_OPTIONS:-}" ]; then
    mb_skip_part "cli_budget: the address-space limit cases (ulimit -v): AddressSanitizer reserves terabytes of it"
    exit 0
fi

# Under 3 GiB of address space: 40000^2 (1.6e9 texels, over 10 GiB) is refused with the need;
# the high poly named is not even a mesh, so the refusal came before it was read.
echo "not a mesh" >"$T/high.ply"
limit_kb=$((3 * 1024 * 1024))
(
    ulimit -v "$limit_kb"
    expect 1 "$MASKBAKE" bake --low "$W/low.obj" --high "$T/high.ply" --size 40000 --out "$T/big" --quiet
) || exit 1
grep -Eq "needs about [0-9.]+ GiB, [0-9.]+ GiB available" "$T/err" || fail "no need in: $(cat "$T/err")"
grep -q "40000x40000" "$T/err" || fail "size not named: $(cat "$T/err")"
[ "$(wc -l <"$T/err")" -eq 1 ] || fail "not one line: $(cat "$T/err")"
[ ! -e "$T/big/mask.png" ] || fail "an output was written"
need=$(sed -E 's/.*needs about ([0-9.]+) GiB.*/\1/' "$T/err")
awk -v n="$need" 'BEGIN { exit !(n >= 10 && n <= 60) }' || fail "need $need GiB for 1.6e9 texels"

# A small bake under the same limit runs.
(
    ulimit -v "$limit_kb"
    expect 0 "$MASKBAKE" "${B[@]}" --size 64 --out "$T/small"
) || exit 1
[ -s "$T/small/mask.png" ] || fail "the small bake wrote no mask.png"
