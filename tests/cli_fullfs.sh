#!/usr/bin/env bash
# cli_fullfs.sh - an output folder that fills up: every write of `bake` and `pack` that fails
# for want of space (ENOSPC on a small tmpfs, where the machine lets the test mount one) or of a
# file-size limit (RLIMIT_FSIZE, always) is exit 4 with one line naming the file, and the
# previous bake's files stay as they were, report.json included, so the next bake owns them.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-fullfs
mb_fixture plane

bake() { # bake OUT SEED [more flags]
    local out=$1 seed=$2
    shift 2
    "$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --out "$out" --size 128 --samples 4 --metallic 0 \
        --quiet --channels-exr --seed "$seed" "$@"
}

# check_failed OUT : the last run failed with exit 4 and one line, and OUT holds the files of
# the previous bake unchanged and no staging folder.
check_failed() {
    [ "$rc" -eq 4 ] || fail "exit $rc, expected 4: $(cat "$T/err")"
    [ "$(wc -l <"$T/err")" -eq 1 ] || fail "not one line: $(cat "$T/err")"
    grep -q "^maskbake [a-z]*: $1/[a-z_.]*\.[a-z]*: " "$T/err" || fail "no output file named: $(cat "$T/err")"
    (cd "$1" && md5sum -c --quiet "$T/before.md5") || fail "a previous output changed after: $(cat "$T/err")"
    ! ls -a "$1" | grep -q -- "maskbake-\|\.tmp" || fail "staging or temporary files left: $(ls -a "$1")"
}

# A file-size limit below the largest output but above the smallest: the first outputs fit,
# a later one does not. SIGXFSZ is ignored so the write itself fails with EFBIG.
bake "$T/lim" 1 --outputs orm,mask,gltf >/dev/null
(cd "$T/lim" && md5sum ./* >"$T/before.md5")
orm=$(stat -c %s "$T/lim/orm.png") mask=$(stat -c %s "$T/lim/mask.png")
[ "$orm" -lt "$mask" ] || fail "the fixture needs orm.png smaller than mask.png: $orm, $mask"
limit=$(((orm + mask) / 2 / 1024 + 1))
rc=0
(trap '' XFSZ; ulimit -f "$limit"; bake "$T/lim" 2 --outputs orm,mask,gltf) >"$T/out" 2>"$T/err" || rc=$?
check_failed "$T/lim"
grep -q "mask.png: write failed: File too large" "$T/err" || fail "EFBIG reason: $(cat "$T/err")"
expect 0 bake "$T/lim" 3 --outputs orm,mask,gltf # still this bake's folder: no --force needed

# pack: the map under the limit stays as it was.
expect 0 "$MASKBAKE" pack --r 0.5 --g "$T/lim/orm.png:r" --b 0 --a "$T/lim/mask.png:a" -o "$T/packed.png"
md5sum "$T/packed.png" >"$T/packed.md5"
rc=0
(trap '' XFSZ; ulimit -f 1; "$MASKBAKE" pack --r 0.2 --g "$T/lim/orm.png:r" --b 0 --a "$T/lim/mask.png:a" \
    -o "$T/packed.png" --force) >"$T/out" 2>"$T/err" || rc=$?
[ "$rc" -eq 4 ] && [ "$(wc -l <"$T/err")" -eq 1 ] || fail "pack: exit $rc: $(cat "$T/err")"
md5sum -c --quiet "$T/packed.md5" || fail "pack replaced its previous output"
! ls -a "$T" | grep -q "\.tmp" || fail "pack left a temporary file"

# A real full filesystem: a small tmpfs, filled to leave every amount of room from none to
# what a whole bake needs, so each write path (PNG, EXR, glTF, .bin, report) meets ENOSPC.
M="$T/mnt"
if ! mb_small_tmpfs "$M" 1m; then
    mb_skip_part "cli_fullfs: the full-tmpfs (ENOSPC) cases: a tmpfs mount is not permitted here (the RLIMIT_FSIZE cases ran)"
    exit 0
fi
bake "$M/out" 1 >/dev/null
(cd "$M/out" && md5sum ./* >"$T/before.md5")
need=$(du -sb "$M/out" | cut -f1)
failed=0 seed=2
for room in $(seq 0 4096 $((need + 32768))); do
    avail=$(df -B1 --output=avail "$M" | tail -1)
    [ "$avail" -gt "$room" ] && head -c $((avail - room)) /dev/zero >"$M/filler" 2>/dev/null || true
    rc=0
    bake "$M/out" "$seed" >"$T/out" 2>"$T/err" || rc=$?
    rm -f "$M/filler"
    if [ "$rc" -ne 0 ]; then
        check_failed "$M/out"
        failed=$((failed + 1))
    else
        (cd "$M/out" && md5sum ./* >"$T/before.md5")
    fi
    seed=$((seed + 1))
done
[ "$failed" -ge 4 ] || fail "only $failed runs met a full disk"
[ "$rc" -eq 0 ] || fail "with room for a whole bake it still failed: $(cat "$T/err")"
echo "cli_fullfs: $failed runs met ENOSPC, each exit 4 with the previous bake intact"
echo "cli_fullfs: ok"
