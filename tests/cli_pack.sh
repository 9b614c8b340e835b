#!/bin/bash
# cli_pack.sh - `maskbake pack` end to end: images and constants land in the right channels,
# sizes are checked, usage errors exit 2, inputs are never overwritten. Read-back goes through
# oiiotool with unassociated alpha (its default read would multiply RGB by A).
set -u
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
# Every check runs even after a failure (MB_KEEP_GOING), and the files stay for inspection.
MB_KEEP_GOING=1
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_pack
cd "$T" || exit 1

# One oiiotool process reads every output (each process costs about a second on a busy box):
# stats_of FILE... records the 8-bit Min/Max lines; stat_line FILE Min|Max prints one of them.
stats_of() {
    local args=()
    # --iconfig applies to the next input only; "@" would start an oiiotool expression
    for f in "$@"; do
        args+=(--echo "FILE $f" --iconfig oiio:UnassociatedAlpha 1 "$f" --printstats)
    done
    oiiotool "${args[@]}" >>stats.txt 2>&1
}
stat_line() {
    awk -v f="FILE $1" -v w="Stats $2:" '
        $0 == f { on = 1; next }
        /^FILE / { on = 0 }
        on && index($0, w) { sub(/^ *Stats [A-Za-z]+: /, ""); sub(/ \(of [0-9]+\) *$/, ""); gsub(/ +/, " "); print; exit }
    ' stats.txt
}

checksum() { cksum "$1" | cut -d' ' -f1-2; }

# ---------------------------------------------------------------- inputs
oiiotool --pattern fill:color=0.25 16x8 1 -d uint8 -o metal.png \
    --pattern fill:color=0.75 16x8 1 -d half -o ao.exr \
    --pattern fill:color=0.2 16x8 1 -d uint8 -o rough.png \
    --pattern fill:color=0.2 16x8 1 -d uint16 -o rough16.png \
    --pattern fill:left=0:right=1 16x8 1 -d uint8 -o ramp.png \
    --pattern fill:color=0.5 8x8 1 -d uint8 -o small.png \
    --pattern fill:color=0.3,0.6,1 16x8 3 -d uint8 -o normal.png || exit 1

# ---------------------------------------------------------------- outputs
expect 0 "$MASKBAKE" pack --layout hdrp-mask --r metal.png --g ao.exr --b 1 --a rough.png:invert \
    --no-dither -o mask.png
expect 0 "$MASKBAKE" pack --r ramp.png --g 1 --no-dither -o ramp_mask.png
expect 0 "$MASKBAKE" pack --r ramp.png --g 1 -o ramp_dithered.png
# dithered by default, and deterministically: same command twice = same bytes
expect 0 "$MASKBAKE" pack --r 0.5012 --g 0.5012 --size 64x64 -o d1.png
expect 0 "$MASKBAKE" pack --r 0.5012 --g 0.5012 --size 64x64 -o d2.png
cmp -s d1.png d2.png || fail "dithered output is not deterministic"
# EXR and TIFF writers put the time into a file unless told a date: a second apart, the same
# command still writes the same bytes (it did not, before the writer was given an empty date).
for ext in exr tif; do
    expect 0 "$MASKBAKE" pack --r ao.exr --g 0.25 --size 16x8 -o "t1.$ext"
    sleep 1.1
    expect 0 "$MASKBAKE" pack --r ao.exr --g 0.25 --size 16x8 -o "t2.$ext"
    cmp -s "t1.$ext" "t2.$ext" || fail "two packs to .$ext a second apart differ in bytes"
done
expect 0 "$MASKBAKE" pack --layout gltf-orm --r ao.exr --g rough.png --b metal.png --no-dither -o orm.png
expect 0 "$MASKBAKE" pack --layout hdrp-detail --albedo metal.png --normal normal.png --b 0.5 \
    --no-dither -o detail.png
expect 0 "$MASKBAKE" pack --layout hdrp-detail --normal normal.png --normal-y-flip --no-dither \
    -o detail_dx.png
expect 0 "$MASKBAKE" pack --r metal.png --g ao.exr --format half -o mask.exr
expect 0 "$MASKBAKE" pack --r metal.png --format u16 -o mask16.png
expect 3 "$MASKBAKE" pack --r metal.png --g small.png -o mismatch.png
grep -q "small.png" "$T/err" && grep -q "metal.png" "$T/err" || fail "size error does not name both files"
[ -e mismatch.png ] && fail "mismatch.png written despite the error"
expect 0 "$MASKBAKE" pack --r metal.png --g small.png --resize -o resized.png
# integer sources of different depths: refused unless --resize (float EXR mixes with any depth)
expect 3 "$MASKBAKE" pack --r metal.png --a rough16.png -o depths.png
grep -q "rough16.png" "$T/err" && grep -q "8-bit" "$T/err" || fail "depth error unclear: $(cat "$T/err")"
[ -e depths.png ] && fail "depths.png written despite the error"
expect 0 "$MASKBAKE" pack --r metal.png --a rough16.png --resize -o depths.png
expect 2 "$MASKBAKE" pack --r 0.5 -o nosize.png

# ---------------------------------------------------------------- where the channels landed
stats_of mask.png ramp_mask.png d1.png orm.png detail.png detail_dx.png
# R = 0.25 -> 64, G = 0.75 -> 191, B = 1 -> 255, A = 1 - 0.2 -> 204 (of 255), constant planes
[ "$(stat_line mask.png Min)" = "64 191 255 204" ] || fail "mask.png min: $(stat_line mask.png Min)"
[ "$(stat_line mask.png Max)" = "64 191 255 204" ] || fail "mask.png max: $(stat_line mask.png Max)"
# channels not given are 0.5 (128 of 255)
[ "$(stat_line ramp_mask.png Min)" = "0 255 128 128" ] || fail "defaults: $(stat_line ramp_mask.png Min)"
# 0.5012 * 255 = 127.8: dither mixes 127 and 128 in every channel (the 0.5 defaults too)
[ "$(stat_line d1.png Min)" = "127 127 127 127" ] || fail "dither min: $(stat_line d1.png Min)"
[ "$(stat_line d1.png Max)" = "128 128 128 128" ] || fail "dither max: $(stat_line d1.png Max)"
# glTF ORM: three channels, as given (R ao 0.75, G roughness 0.2, B metallic 0.25)
[ "$(stat_line orm.png Min)" = "191 51 64" ] || fail "orm.png: $(stat_line orm.png Min)"
# HDRP detail map: R albedo, normal X (0.3) -> A, Y (0.6) -> G; DirectX flip gives G = 1 - Y
[ "$(stat_line detail.png Min)" = "64 153 128 77" ] || fail "detail.png: $(stat_line detail.png Min)"
[ "$(stat_line detail_dx.png Min)" = "128 102 128 77" ] || fail "detail_dx.png: $(stat_line detail_dx.png Min)"

# a gradient keeps its place: the output's R equals the source image texel for texel
# (with dither too: an 8-bit source is already on the 8-bit grid, so it passes through exactly)
oiiotool --iconfig oiio:UnassociatedAlpha 1 ramp_mask.png --ch R -o ramp_r.png \
    --iconfig oiio:UnassociatedAlpha 1 ramp_dithered.png --ch R -o ramp_dr.png
idiff -q ramp_r.png ramp.png >/dev/null 2>&1 || fail "R of ramp_mask.png differs from ramp.png"
idiff -q ramp_dr.png ramp.png >/dev/null 2>&1 || fail "R of ramp_dithered.png differs from ramp.png"

iinfo mask.png mask.exr mask16.png resized.png >info.txt 2>&1
grep -q "^mask.png *: *16 x *8, 4 channel, uint8 png" info.txt || fail "mask.png: $(grep mask.png info.txt)"
grep -q "^mask.exr *: *16 x *8, 4 channel, half openexr" info.txt || fail "mask.exr: $(grep mask.exr info.txt)"
grep -q "^mask16.png *: *16 x *8, 4 channel, uint16 png" info.txt || fail "mask16.png: $(grep mask16 info.txt)"
grep -q "^resized.png *: *16 x *8" info.txt || fail "resized.png: $(grep resized info.txt)"

# ---------------------------------------------------------------- usage errors
expect 2 "$MASKBAKE" pack --bogus -o x.png
expect 2 "$MASKBAKE" pack --r metal.png
expect 2 "$MASKBAKE" pack --layout hdrp-nope --r metal.png -o x.png
expect 2 "$MASKBAKE" pack --r 1.5 --size 4x4 -o x.png
expect 2 "$MASKBAKE" pack --r metal.png --format u12 -o x.png
expect 2 "$MASKBAKE" pack --r metal.png --format u16 -o x.tga
expect 2 "$MASKBAKE" pack --r metal.png --size 0x4 -o x.png
expect 2 "$MASKBAKE" pack --layout hdrp-mask --normal normal.png -o x.png
expect 2 "$MASKBAKE" pack --r metal.png -o x.png stray
[ -e x.png ] || [ -e x.tga ] && fail "a usage error wrote an output"
expect 0 "$MASKBAKE" pack --help
for flag in --layout --r --g --b --a --normal --albedo --normal-y-flip --resize --size --format \
    --no-dither --force --output; do
    grep -q -- "$flag" "$T/out" || fail "--help does not document $flag"
done
grep -q "maskbake pack --layout hdrp-mask" "$T/out" || fail "--help has no example"

# ---------------------------------------------------------------- inputs are never overwritten
before=$(checksum metal.png)
expect 2 "$MASKBAKE" pack --r metal.png --g 1 -o metal.png
expect 2 "$MASKBAKE" pack --r metal.png --g 1 --force -o ./metal.png
grep -q "input" "$T/err" || fail "refusal does not say why: $(cat "$T/err")"
[ "$(checksum metal.png)" = "$before" ] || fail "metal.png changed"

# an existing output needs --force
before=$(checksum mask.png)
expect 4 "$MASKBAKE" pack --r 0 -o mask.png --size 16x8
[ "$(checksum mask.png)" = "$before" ] || fail "mask.png replaced without --force"
expect 0 "$MASKBAKE" pack --r 0 -o mask.png --size 16x8 --force
[ "$(checksum mask.png)" != "$before" ] || fail "mask.png not replaced with --force"

# unwritable output: exit 4, no temporary left behind
expect 4 "$MASKBAKE" pack --r 0 --size 4x4 -o no/such/dir/out.png
ls -a | grep -q '\.tmp-' && fail "temporary files left: $(ls -a | grep '\.tmp-')"

mb_finish
echo "cli_pack: all checks passed"
