# lib.sh - scaffolding shared by the bash CLI tests; source it with
#   source "$MB_SOURCE_DIR/tests/lib.sh"
# It works under `set -euo pipefail` and under plain `set -u` alike.

# mb_scratch NAME : makes a fresh scratch directory "$MB_TEST_TMP/NAME.<pid>" as $T and removes
# it when the script exits, except after counted failures (MB_KEEP_GOING=1), when it is kept
# for inspection.
mb_scratch() {
    : "${MB_TEST_TMP:?}"
    T="$MB_TEST_TMP/$1.$$"
    rm -rf "$T"
    mkdir -p "$T"
    trap mb_cleanup EXIT
}

# mb_cleanup [STATUS] : the EXIT trap of mb_scratch. A script that would exit 0 after a part of
# it could not run (mb_skip_part) exits 77 instead, which ctest reports as skipped
# (SKIP_RETURN_CODE). A trap of a script's own that runs commands first passes the script's
# status: trap 'rc=$?; ...; mb_cleanup $rc' EXIT.
mb_cleanup() {
    local rc=$?
    [ $# -eq 0 ] || rc=$1
    if [ "${mb_failures:-0}" -ne 0 ]; then
        echo "files kept in $T" >&2
    else
        rm -rf "$T"
    fi
    if [ "$rc" -eq 0 ] && [ -n "${mb_skipped:-}" ]; then
        printf 'SKIP: %s part(s) could not run here:%b\n' "$mb_skip_count" "$mb_skipped"
        exit 77
    fi
}

# mb_skip_part WHAT : notes (and prints) a part of the test that could not run here, e.g. a tool
# that is missing; the script goes on, and exits 77 at the end instead of 0 (mb_cleanup).
mb_skipped=""
mb_skip_count=0
mb_skip_part() {
    echo "SKIP: $*"
    mb_skipped="$mb_skipped\n  - $*"
    mb_skip_count=$((mb_skip_count + 1))
}

# fail MESSAGE... : reports a failed check on stderr and exits 1; with MB_KEEP_GOING=1 it
# counts the failure in $mb_failures instead and returns, for mb_finish to report at the end.
mb_failures=0
fail() {
    echo "FAIL: $*" >&2
    if [ "${MB_KEEP_GOING:-0}" = 1 ]; then
        mb_failures=$((mb_failures + 1))
        return 0
    fi
    exit 1
}

# mb_finish : ends a MB_KEEP_GOING script: exit 1 when any check failed.
mb_finish() {
    if [ "$mb_failures" -ne 0 ]; then
        echo "$mb_failures failure(s)" >&2
        exit 1
    fi
}

# expect CODE CMD... : runs CMD with stdout in $T/out and stderr in $T/err, and fails (showing
# the stderr) unless it exits with CODE.
expect() {
    local want=$1 got=0
    shift
    "$@" >"$T/out" 2>"$T/err" || got=$?
    [ "$got" -eq "$want" ] || { cat "$T/err" >&2; fail "exit $got, expected $want: $*"; }
}

# one_line_error CODE FRAGMENT CMD... : CMD exits CODE with exactly one stderr line holding FRAGMENT.
one_line_error() {
    local code=$1 fragment=$2
    shift 2
    expect "$code" "$@"
    [ "$(wc -l <"$T/err")" -eq 1 ] || fail "stderr is not one line: $(cat "$T/err")"
    grep -qF -- "$fragment" "$T/err" || fail "stderr lacks '$fragment': $(cat "$T/err")"
}

# mb_small_tmpfs DIR SIZE : mounts a tmpfs of SIZE (e.g. 1m) at DIR (made here) and unmounts it
# when the script exits; returns 1, mounting nothing, where the machine does not permit it.
mb_small_tmpfs() {
    mkdir -p "$1"
    mount -t tmpfs -o "size=$2" tmpfs "$1" 2>/dev/null || return 1
    mb_tmpfs_mounts="${mb_tmpfs_mounts:-} $1"
    trap 'rc=$?; for m in $mb_tmpfs_mounts; do umount "$m" 2>/dev/null || true; done; mb_cleanup $rc' EXIT
}

# mb_fill DIR : fills the file system holding DIR (a small tmpfs) to its last byte with DIR/filler.
mb_fill() {
    head -c "$(df -B1 --output=avail "$1" | tail -1)" /dev/zero >"$1/filler" 2>/dev/null || true
    cat /dev/zero >>"$1/filler" 2>/dev/null || true
}

# mb_fixture NAME : sets W to a directory holding fixture NAME's low.obj and high.ply: the copy
# committed under $MB_SOURCE_DIR/fixtures when there is one, else one that $MB_FIXTURES_BIN
# generates into $T/NAME (call mb_scratch first).
mb_fixture() {
    W="$MB_SOURCE_DIR/fixtures/$1"
    if [ ! -f "$W/low.obj" ] || [ ! -f "$W/high.ply" ]; then
        W="$T/$1"
        "${MB_FIXTURES_BIN:?}" "$1" "$W" >/dev/null
    fi
}

# mb_channel_ranges FILE : prints "min max" of each channel of an image, one channel a line, in
# the file's own units (8- or 16-bit codes for integer files); alpha is read unassociated.
mb_channel_ranges() {
    oiiotool --iconfig oiio:UnassociatedAlpha 1 "$1" --printstats > "$T/.ranges"
    python3 - "$T/.ranges" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
mins = re.search(r"Stats Min:([^(]*)", text).group(1).split()
maxs = re.search(r"Stats Max:([^(]*)", text).group(1).split()
for lo, hi in zip(mins, maxs):
    print(lo, hi)
PY
}

# mb_job_fixtures : sets J to "$T/jobs", a copy of fixtures/jobs with what its jobs read next to
# it: the committed well fixture as "$T/well" (the jobs say ../well) and the generated painted/
# and materials/ meshes (call mb_scratch first).
mb_job_fixtures() {
    J="$T/jobs"
    mkdir -p "$J"
    cp "$MB_SOURCE_DIR"/fixtures/jobs/*.json "$J/"
    ln -sfn "$MB_SOURCE_DIR/fixtures/well" "$T/well"
    "${MB_FIXTURES_BIN:?}" painted-plane "$J/painted" >/dev/null
    "$MB_FIXTURES_BIN" two-materials "$J/materials" --format glb >/dev/null
}

# mb_pixel FILE X Y : prints the values of texel (X, Y) of an image as stored (8- or 16-bit codes
# for integer files), space-separated; alpha is read unassociated.
mb_pixel() {
    oiiotool --iconfig oiio:UnassociatedAlpha 1 --dumpdata "$1" | grep -F "Pixel ($2, $3):" | sed 's/.*: //; s/ (.*//'
}

# mb_validate_gltf FILE : fails unless the Khronos validator passes FILE (with the buffers and
# images it references); where node or the validator (scripts/node) is missing, the validation
# is a skipped part (mb_skip_part): the script then ends as skipped, not passed.
mb_validate_gltf() {
    if ! command -v node >/dev/null; then
        mb_skip_part "glTF validation of ${1##*/}: node is not installed"
        return 0
    fi
    local rc=0
    node "$MB_SOURCE_DIR/scripts/validate_gltf.mjs" "$1" >"$T/.validate" 2>&1 || rc=$?
    if [ "$rc" -eq 77 ]; then
        mb_skip_part "glTF validation of ${1##*/}: $(tail -1 "$T/.validate")"
        return 0
    fi
    [ "$rc" -eq 0 ] || { cat "$T/.validate" >&2; fail "$1 does not validate"; }
}

# mb_slow_jobs DIR OUT N : N job files DIR/jobs/slowI.json baking the well (DIR/low.obj,
# DIR/high.ply) at 256x256, 64 samples, seed I into OUT<I> (relative to DIR/jobs), and the
# manifest DIR/slow.json listing them: bakes long enough for a batch to be stopped midway.
mb_slow_jobs() {
    local dir=$1 out=$2 n=$3 list="" i
    for i in $(seq "$n"); do
        cat >"$dir/jobs/slow$i.json" <<JSON
{"low": "../low.obj", "high": "../high.ply", "out": "$out$i", "size": 256, "samples": 64, "seed": $i,
 "channels": {"metallic": 0}, "outputs": ["mask", "orm"]}
JSON
        list="$list${list:+, }\"jobs/slow$i.json\""
    done
    echo "{\"jobs\": [$list]}" >"$dir/slow.json"
}

# mb_input_warning REPORT PREFIX : report.json REPORT's input_warnings is exactly one line and it
# starts with PREFIX; exit 1 (with the list) otherwise.
mb_input_warning() {
    python3 -c 'import json, sys
w = json.load(open(sys.argv[1]))["input_warnings"]
assert len(w) == 1 and w[0].startswith(sys.argv[2]), w' "$1" "$2"
}
