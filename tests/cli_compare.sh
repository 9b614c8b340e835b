#!/usr/bin/env bash
# cli_compare.sh - `maskbake compare`: identical images pass, a known perturbation gives the
# figures worked out by hand and fails the limits it exceeds, 4-channel PNGs are read without
# premultiplication, folders pair files by name (a missing one fails), mismatched sizes and
# channel counts exit 3, and the difference image never lands on an input.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_compare
cd "$T"

# json_check FILE PYTHON : runs PYTHON with j = the JSON object in FILE (compare's stdout).
json_check() {
    python3 - "$1" "$2" <<'PY'
import json, math, sys
j = json.load(open(sys.argv[1]))
exec(sys.argv[2])
PY
}

# a.png: constant (0.5, 0.25, 1); b.png: the same with a 4 x 4 block of G = 1 at (5, 7).
# In 8-bit codes G goes 64 -> 255: max error 191/255 = 0.749020 on 16 of 1024 texels, so the
# RMSE is 0.749020 / 8 = 0.093627, the bias -16 * 0.749020 / 1024 = -0.011703 and the PSNR
# 20 log10(1 / 0.093627) = 20.57 dB.
oiiotool --pattern constant:color=0.5,0.25,1 32x32 3 -d uint8 -o a.png
oiiotool a.png --fill:color=0.5,1,1 4x4+5+7 -d uint8 -o b.png

# Identical images pass, with no limit given (which means: equal).
expect 0 "$MASKBAKE" compare a.png a.png --json
cp "$T/out" same.json
json_check same.json '
assert j["result"] == "pass", j
f = j["files"][0]
assert f["status"] == "pass" and f["width"] == 32 and len(f["channels"]) == 3, f
for c in f["channels"]:
    assert c["rmse"] == 0 and c["max_abs"] == 0 and c["psnr"] is None and c["pass"], c'

# The perturbed pair: any difference fails without limits (exit 1) ...
expect 1 "$MASKBAKE" compare a.png b.png
grep -q "^  G .*over --max-abs 0" "$T/out" || fail "the failing channel is not marked: $(cat "$T/out")"
# ... and the figures are the ones worked out above.
expect 1 "$MASKBAKE" compare a.png b.png --max-rmse 0.05 --json
cp "$T/out" perturbed.json
json_check perturbed.json '
f = j["files"][0]
r, g, b = f["channels"]
assert f["status"] == "fail" and j["result"] == "fail", f
assert r["rmse"] == 0 and b["rmse"] == 0 and r["pass"] and b["pass"], (r, b)
assert abs(g["max_abs"] - 191 / 255) < 1e-6 and g["max_at"] == [5, 7], g
assert abs(g["rmse"] - 191 / 255 / 8) < 1e-6, g
assert abs(g["bias"] + 16 * 191 / 255 / 1024) < 1e-6, g
assert abs(g["psnr"] - 20 * math.log10(8 * 255 / 191)) < 1e-4, g
assert not g["pass"]'
# Each limit on its own side of the measured figure: within passes, over fails.
expect 0 "$MASKBAKE" compare a.png b.png --max-rmse 0.094
expect 1 "$MASKBAKE" compare a.png b.png --max-rmse 0.093
expect 0 "$MASKBAKE" compare a.png b.png --max-abs 0.75
expect 1 "$MASKBAKE" compare a.png b.png --max-abs 0.74
expect 0 "$MASKBAKE" compare a.png b.png --psnr-min 20.5
expect 1 "$MASKBAKE" compare a.png b.png --psnr-min 20.6
expect 0 "$MASKBAKE" compare a.png b.png --max-bias 0.012
expect 1 "$MASKBAKE" compare a.png b.png --max-bias 0.011
expect 1 "$MASKBAKE" compare a.png b.png --max-rmse 1 --max-abs 0.5
grep -q "over --max-abs 0.5" "$T/out" || fail "the exceeded limit is not named: $(cat "$T/out")"

# The difference image: one grey panel per channel (3 x 32 wide); G's panel holds the block
# at full scale (gain 1 / 0.749), the others are black.
expect 1 "$MASKBAKE" compare a.png b.png --diff d.png
oiiotool --info d.png | grep -q "96 x  *32, 1 channel" || fail "diff panels: $(oiiotool --info d.png)"
oiiotool d.png --cut 32x32+32+0 --printstats > g.stats
grep -q "Stats Max: 1.000000 " g.stats || fail "the G panel's block is not full scale: $(cat g.stats)"
oiiotool d.png --cut 4x4+37+7 --printstats > block.stats
grep -q "Stats Min: 1.000000 " block.stats || fail "the block is not where it differs: $(cat block.stats)"
oiiotool d.png --cut 32x32+0+0 --printstats > r.stats
grep -q "Stats Max: 0.000000 " r.stats || fail "the R panel is not black: $(cat r.stats)"
# ... never written over an input (exit 2, the input byte-identical).
sum=$(cksum < a.png)
expect 2 "$MASKBAKE" compare a.png b.png --diff a.png
grep -q "a.png" "$T/err" || fail "refusal does not name the input: $(cat "$T/err")"
[ "$(cksum < a.png)" = "$sum" ] || fail "--diff overwrote an input"

# A 4-channel PNG is read with unassociated alpha: only A differs between these two, so a
# reader that premultiplied R, G, B by A would report G differences.
"$MASKBAKE" pack --r 0.5 --g 0.8 --b 1 --a 0.2 --size 16x16 --no-dither -o m1.png >/dev/null
"$MASKBAKE" pack --r 0.5 --g 0.8 --b 1 --a 0.3 --size 16x16 --no-dither -o m2.png >/dev/null
expect 1 "$MASKBAKE" compare m1.png m2.png --json
cp "$T/out" alpha.json
json_check alpha.json '
ch = j["files"][0]["channels"]
assert [c["name"] for c in ch] == ["R", "G", "B", "A"], ch
assert all(c["rmse"] == 0 for c in ch[:3]), ch
assert abs(ch[3]["max_abs"] - 26 / 255) < 1e-6, ch[3]'

# Sizes or channel counts that differ: exit 3, one line naming both files and what differs.
oiiotool --pattern constant:color=0.5,0.25,1 16x16 3 -d uint8 -o small.png
expect 3 "$MASKBAKE" compare a.png small.png
grep -q "a.png and small.png: sizes differ: 32 x 32 and 16 x 16" "$T/err" || fail "size mismatch: $(cat "$T/err")"
[ "$(wc -l < "$T/err")" -eq 1 ] || fail "not one line: $(cat "$T/err")"
oiiotool --pattern constant:color=0.5,0.25,1,1 32x32 4 -d uint8 -o four.png
expect 3 "$MASKBAKE" compare a.png four.png
grep -q "channel counts differ: 3 and 4" "$T/err" || fail "channel mismatch: $(cat "$T/err")"
# Unreadable inputs: exit 3.
expect 3 "$MASKBAKE" compare a.png nonexistent.png
grep -q "nonexistent.png" "$T/err" || fail "missing input not named: $(cat "$T/err")"
echo "not an image" > junk.png
expect 3 "$MASKBAKE" compare a.png junk.png
grep -q "junk.png" "$T/err" || fail "unreadable input not named: $(cat "$T/err")"

# Folders: pairs by name. A holds same/changed/only-a, B same/changed/only-b plus files that
# are not images (ignored).
mkdir A B
cp a.png A/same.png; cp a.png B/same.png
cp a.png A/changed.png; cp b.png B/changed.png
cp a.png A/only-a.png; cp a.png B/only-b.png
echo '{}' > A/report.json; echo '{"x": 1}' > B/report.json
expect 1 "$MASKBAKE" compare A B --max-abs 0.5 --json
cp "$T/out" folders.json
cp "$T/err" folders.err
json_check folders.json '
status = {f["name"]: f["status"] for f in j["files"]}
assert status == {"changed.png": "fail", "only-a.png": "missing_in_b", "only-b.png": "missing_in_a",
                  "same.png": "pass"}, status
assert j["result"] == "fail"'
grep -q "only-a.png: only in A" folders.err || fail "missing file not named: $(cat folders.err)"
grep -q "only-b.png: only in B" folders.err || fail "missing file not named: $(cat folders.err)"
# A missing file alone fails (exit 1), even when every pair matches.
rm B/only-b.png A/changed.png B/changed.png
expect 1 "$MASKBAKE" compare A B
grep -q "only-a.png" "$T/err" || fail "missing file not named: $(cat "$T/err")"
cp a.png B/only-a.png
expect 0 "$MASKBAKE" compare A B
# A size mismatch inside folders: exit 3, and the other pairs are still reported.
cp small.png B/same.png
expect 3 "$MASKBAKE" compare A B
grep -q "same.png.*sizes differ" "$T/err" || fail "folder size mismatch: $(cat "$T/err")"
grep -q "^only-a.png: ok" "$T/out" || fail "other pairs not reported: $(cat "$T/out")"
# --diff with folders is a folder of NAME.diff.png, never one of the compared folders.
cp a.png B/same.png
expect 0 "$MASKBAKE" compare A B --diff D
[ -s D/same.png.diff.png ] && [ -s D/only-a.png.diff.png ] || fail "diff folder: $(ls D)"
expect 2 "$MASKBAKE" compare A B --diff B
# An empty pair of folders has nothing to compare: exit 3.
mkdir E1 E2
expect 3 "$MASKBAKE" compare E1 E2

# Usage errors: exit 2.
expect 2 "$MASKBAKE" compare a.png
expect 2 "$MASKBAKE" compare a.png A
expect 2 "$MASKBAKE" compare a.png b.png --max-rmse -1
expect 2 "$MASKBAKE" compare a.png b.png --bogus
expect 0 "$MASKBAKE" compare --help
grep -q -- "--psnr-min" "$T/out" || fail "--help lacks --psnr-min"
expect 0 "$MASKBAKE" --help
grep -q "compare" "$T/out" || fail "maskbake --help does not list compare"
echo "cli_compare: ok"
