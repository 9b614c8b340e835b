#!/usr/bin/env bash
# cli_bake_channels.sh - channel placement of `maskbake bake`: on the unoccluded plane (AO is
# exactly 1) with known constants, the HDRP mask map holds R metallic, G AO, B detail mask,
# A smoothness, and the glTF ORM map R AO, G 1 - smoothness, B metallic. 16-bit, undithered, so
# every channel is one exact code: round(v * 65535).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_bake_channels

expect 0 "$MB_FIXTURES_BIN" plane "$T/plane"
expect 0 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/plane/high.ply" --out "$T/o" \
    --size 32 --samples 16 --quiet --depth 16 --no-dither \
    --metallic 0.25 --detail-mask 0.6 --smoothness 0.8


code() { python3 -c "print(round($1 * 65535))"; }

check_layout() { # FILE NAME VALUE... : each channel is exactly its value everywhere
    local file=$1 name=$2
    shift 2
    local i=0
    while read -r lo hi; do
        local want
        want=$(code "$1")
        [ "$lo" = "$want" ] && [ "$hi" = "$want" ] ||
            fail "$name channel $i: codes $lo..$hi, expected $want ($1)"
        shift
        i=$((i + 1))
    done < <(mb_channel_ranges "$file")
    [ "$#" -eq 0 ] || fail "$name has $i channels, expected $((i + $#))"
}

check_layout "$T/o/mask.png" mask 0.25 1 0.6 0.8
check_layout "$T/o/orm.png" orm 1 0.2 0.25

# The constant AO source: G takes the constant and no AO ray is traced.
expect 0 "$MASKBAKE" bake --low "$T/plane/low.obj" --high "$T/plane/high.ply" --out "$T/c" \
    --size 32 --quiet --depth 16 --no-dither --ao 0.4
check_layout "$T/c/mask.png" mask-constant-ao 0.5 0.4 0.5 0.5
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['rays']['ao']==0, r['rays']" \
    "$T/c/report.json" || fail "a constant AO traced rays"

echo "cli_bake_channels: ok"
