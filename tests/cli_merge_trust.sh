#!/usr/bin/env bash
# cli_merge_trust.sh - `maskbake merge` refuses what would make it lie (exit 3, naming the part
# and the file): shards that read another high poly or other low-poly UVs, a part's image that
# is another part's, inputs changed after the shards ran. It has its own guard and --force (a
# user's mask.png needs merge's --force, whatever the shards were given), writes a fresh stamp
# (the unsharded bake's, never an older one left in the folder), takes the shards' output
# folders (merge DIR1 DIR2), and merges shards of --ao-distance 0 (unlimited).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_merge_trust

D="$MB_SOURCE_DIR/fixtures/demo"
I="$T/in"
mkdir "$I"
cp "$D/low.obj" "$D/high.ply" "$I/"
A=(--low "$I/low.obj" --high "$I/high.ply" --size 32x32 --samples 2 --tile-size 16 --seed 3 --metallic 0 --quiet)

# Flips the lowest bit of a byte: of vertex 5000's x in the PLY (inside the bounds), or of the
# last digit of the first vt line in the OBJ (one UV).
flip() { # FILE
    python3 - "$1" <<'PY'
import sys
path = sys.argv[1]
data = bytearray(open(path, "rb").read())
if path.endswith(".ply"):
    at = data.index(b"end_header\n") + len(b"end_header\n") + 12 * 5000
else:
    vt = data.index(b"\nvt ") + 1
    at = data.index(b"\n", vt) - 1
data[at] ^= 1
open(path, "wb").write(bytes(data))
PY
}
shards() { # OUT-PREFIX [extra bake args]: shard K of 2 into PREFIX-K
    local prefix=$1; shift
    for k in 1 2; do expect 0 "$MASKBAKE" bake "${A[@]}" "$@" --shard "$k/2" --out "$prefix-$k"; done
}
# The parts of shards PREFIX-1 and PREFIX-2 as files (rows other than merge DIR1 DIR2).
p1() { echo "$1-1/part-1-of-2.json"; }
p2() { echo "$1-2/part-2-of-2.json"; }
refused() { # WHAT TEXT MERGE-ARGS...: exit 3 naming TEXT, nothing written
    local what=$1 text=$2; shift 2
    expect 3 "$MASKBAKE" merge "$@" --out "$T/refused"
    grep -q "^maskbake merge: .*$text" "$T/err" || fail "$what: the error does not name $text: $(cat "$T/err")"
    [ ! -e "$T/refused" ] || fail "$what: a refused merge wrote $T/refused"
}

# The unsharded bake: what every merge below must equal.
expect 0 "$MASKBAKE" bake "${A[@]}" --out "$T/whole"

# merge DIR1 DIR2: the shards' own output folders, as a farm writes them.
shards "$T/s"
expect 0 "$MASKBAKE" merge "$T/s-1" "$T/s-2" --out "$T/merged"
for f in mask.png orm.png normal.png; do
    cmp -s "$T/whole/$f" "$T/merged/$f" || fail "merge DIR1 DIR2: $f differs from the unsharded bake's"
done

# A fresh stamp: the unsharded bake's, also over an older stamp left in the folder.
stamp() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["stamp"])' "$1"; }
expect 0 "$MASKBAKE" merge "$(p1 "$T/s")" "$(p2 "$T/s")" --out "$T/merged-files"
[ -f "$T/merged-files/stamp.json" ] && [ "$(stamp "$T/merged-files/stamp.json")" = "$(stamp "$T/whole/stamp.json")" ] ||
    fail "the merged folder's stamp is not the unsharded bake's"
expect 0 "$MASKBAKE" bake "${A[@]}" --seed 4 --out "$T/older"
older=$(stamp "$T/older/stamp.json")
expect 0 "$MASKBAKE" merge "$(p1 "$T/s")" "$(p2 "$T/s")" --out "$T/older"
[ "$(stamp "$T/older/stamp.json")" != "$older" ] || fail "merge left the older stamp.json in place"
[ "$(stamp "$T/older/stamp.json")" = "$(stamp "$T/whole/stamp.json")" ] || fail "merge over an older stamp: not fresh"
cmp -s "$T/whole/mask.png" "$T/older/mask.png" || fail "merge over an older bake: mask.png is not the merge's"
# A --skip-unchanged bake of the older settings then bakes (the stamp says what the folder holds).
expect 0 "$MASKBAKE" bake "${A[@]}" --seed 4 --out "$T/older" --skip-unchanged
cmp -s "$T/older/mask.png" "$T/whole/mask.png" && fail "--skip-unchanged skipped over the merged maps"

# merge's own guard and --force: shards baked with --force give merge none.
mkdir "$T/user"
echo "my own mask" > "$T/user/mask.png"
shards "$T/f" --force
expect 4 "$MASKBAKE" merge "$(p1 "$T/f")" "$(p2 "$T/f")" --out "$T/user"
grep -q "^maskbake merge: .*mask.png" "$T/err" || fail "the refusal does not name mask.png: $(cat "$T/err")"
[ "$(cat "$T/user/mask.png")" = "my own mask" ] || fail "merge replaced the user's mask.png without --force"
expect 0 "$MASKBAKE" merge "$(p1 "$T/f")" "$(p2 "$T/f")" --out "$T/user" --force
cmp -s "$T/whole/mask.png" "$T/user/mask.png" || fail "merge --force did not write the merged mask.png"

# A part's image that is another part's (a copy, or a shard stopped between its two renames).
mkdir "$T/swap"
cp "$T/s-1/part-1-of-2.json" "$T/swap/"
cp "$T/s-2/part-2-of-2.exr" "$T/swap/part-1-of-2.exr"
refused "another part's image" "part-1-of-2.exr: not the image" "$T/swap/part-1-of-2.json" "$(p2 "$T/s")"

# An input changed between shard 1 and shard 2: the high poly (inside its bounds), then the low
# poly's UVs. The low poly stays changed for the next check.
changed_between() { # FILE ROLE PREFIX
    expect 0 "$MASKBAKE" bake "${A[@]}" --shard 1/2 --out "$3-1"
    cp "$1" "$1.orig"
    flip "$1"
    expect 0 "$MASKBAKE" bake "${A[@]}" --shard 2/2 --out "$3-2"
    refused "$2 changed between shards" "part-2-of-2.json: baked from other inputs .*$2 .*$(basename "$1") differs" \
        "$(p1 "$3")" "$(p2 "$3")"
}
changed_between "$I/high.ply" "high poly" "$T/h"
cp "$I/high.ply.orig" "$I/high.ply"
changed_between "$I/low.obj" "low poly" "$T/l"
# Shards that agree, from the low poly as it was: the one on disk now is not what they read.
refused "inputs changed since the shards" "changed since the shards read them: .*low.obj differs" "$(p1 "$T/s")" \
    "$(p2 "$T/s")"
cp "$I/low.obj.orig" "$I/low.obj"

# --ao-distance 0 (unlimited): its parts merge into the unsharded bake's maps.
expect 0 "$MASKBAKE" bake "${A[@]}" --ao-distance 0 --out "$T/whole-unlimited"
shards "$T/u" --ao-distance 0
expect 0 "$MASKBAKE" merge "$(p1 "$T/u")" "$(p2 "$T/u")" --out "$T/merged-unlimited"
cmp -s "$T/whole-unlimited/mask.png" "$T/merged-unlimited/mask.png" || fail "--ao-distance 0: merged mask.png differs"
mb_finish
echo "cli_merge_trust: ok"
