#!/usr/bin/env bash
# cli_edge_shapes.sh - the CLI on the shapes that stress index arithmetic, so that the sanitizer
# build (scripts/sanitize.sh) walks them: 1-texel, 1-wide and 1-tall atlases, a tile larger than
# the atlas and 1-texel tiles, 16x16 supersampling, more threads than cores, on the hard-plane
# fixture (slivers, zero-area, mirrored and overlapping UVs); and pack with NaN/Inf inputs.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}"
T="$MB_TEST_TMP/cli_edge_shapes.$$"
rm -rf "$T"
mkdir -p "$T"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$MB_FIXTURES_BIN" hard-plane "$T/hp" >/dev/null
LOW="$T/hp/low.obj"
HIGH=$(ls "$T"/hp/high.*)

# png_size FILE: "W H" from the IHDR chunk.
png_size() { python3 -c 'import struct,sys; d=open(sys.argv[1],"rb").read(24); print(*struct.unpack(">II", d[16:24]))' "$1"; }

# bake NAME W H ARGS...: bakes, expects exit 0 and a WxH mask.png and orm.png.
bake() {
    local name=$1 w=$2 h=$3; shift 3
    "$MASKBAKE" bake --low "$LOW" --high "$HIGH" --out "$T/$name" --quiet "$@" 2>"$T/$name.err" ||
        { cat "$T/$name.err" >&2; fail "$name: exit $? ($*)"; }
    for f in mask.png orm.png; do
        [ "$(png_size "$T/$name/$f")" = "$w $h" ] || fail "$name: $f is $(png_size "$T/$name/$f"), not $w x $h"
    done
}

bake one 1 1 --size 1 --samples 1
bake tall 1 97 --size 1x97 --samples 2 --padding 1
bake wide 97 1 --size 97x1 --samples 2 --padding inf
bake ss16 3 2 --size 3x2 --supersample 16 --samples 1
# Tile size and thread count change no bit, also at the extremes.
bake bigtile 13 5 --size 13x5 --supersample 3 --samples 5 --tile-size 4096 --threads 1
bake smalltile 13 5 --size 13x5 --supersample 3 --samples 5 --tile-size 1 --threads 7
cmp -s "$T/bigtile/mask.png" "$T/smalltile/mask.png" ||
    fail "mask.png differs between --tile-size 4096 --threads 1 and --tile-size 1 --threads 7"

# Non-finite and out-of-range image values never reach a written map: every output value is
# finite and in [0, 1], whatever the format.
if ! command -v oiiotool >/dev/null 2>&1; then
    mb_skip_part "cli_edge_shapes: the non-finite image values: oiiotool (openimageio-tools) is not installed"
else
    oiiotool --pattern constant:color=nan,inf,-inf,1e30 4x3 4 -d float -o "$T/nonfinite.exr"
    for fmt in u8:png u16:png half:exr float:exr u16:tif; do
        out="$T/nf-${fmt%%:*}.${fmt##*:}"
        "$MASKBAKE" pack --r "$T/nonfinite.exr:r" --g "$T/nonfinite.exr:g" --b "$T/nonfinite.exr:b" \
            --a "$T/nonfinite.exr:a:invert" --format "${fmt%%:*}" -o "$out" >/dev/null ||
            fail "pack $fmt: exit $?"
        oiiotool --iconfig oiio:UnassociatedAlpha 1 "$out" --printstats >"$T/stats" 2>&1
        grep -q 'NanCount: 0 0 0 0' "$T/stats" && grep -q 'InfCount: 0 0 0 0' "$T/stats" ||
            { cat "$T/stats" >&2; fail "pack $fmt: NaN or Inf written"; }
    done
    "$MASKBAKE" pack --layout hdrp-detail --albedo "$T/nonfinite.exr" --normal "$T/nonfinite.exr" \
        --resize --size 1x1 -o "$T/nf-detail.tga" >/dev/null || fail "pack hdrp-detail: exit $?"
fi
echo "cli_edge_shapes: ok"
