#!/usr/bin/env bash
# cli_commit_faults.sh - a bake, a shard and a merge killed at every step of their output set's
# commit (output/set.h). strace's fault injection (-e inject=SYSCALL:signal=KILL:when=N) kills
# the run at the Nth rename, renameat, fsync, unlinkat and write, for N = 1, 2, ... until the run
# gets through. After each kill the folder holds the whole previous set (A) or the whole new set
# (B), each as its record lists it, or a journal (C); `compare` then sees one whole set, and the
# next run succeeds without --force, leaving B with no staging folder or temporary behind.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
command -v strace >/dev/null || { echo "strace is not installed"; exit 77; }
strace -f -o /dev/null -e trace=getpid -e inject=getpid:retval=1:when=1 true 2>/dev/null ||
    { echo "strace cannot trace here (ptrace not permitted)"; exit 77; }
mb_scratch cli_commit_faults
mb_fixture well
cd "$T"
# LeakSanitizer cannot run under ptrace (a sanitizer build); every other check stays on.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"

# state DIR REF_A REF_B FILES... : prints A, B or C (see above); fails on anything else. FILES
# are the deterministic files, compared by content with the references; a part's JSON is
# compared by its options_hash. The record must list exactly the visible files, and its lines
# for FILES must be the reference's.
state() {
    python3 - "$@" <<'PY' || fail "after the kill: $(cat "$T/state.err")"
import json, os, sys
run, refs, files = sys.argv[1], {"A": sys.argv[2], "B": sys.argv[3]}, sys.argv[4:]
if os.path.lexists(os.path.join(run, ".maskbake.commit")):
    print("C"); sys.exit(0)
def content(d, f):
    p = os.path.join(d, f)
    if not os.path.exists(p):
        return None
    if f.endswith(".json") and f.startswith("part-"):
        return json.load(open(p))["options_hash"]
    return open(p, "rb").read()
def record(d):
    lines = open(os.path.join(d, ".maskbake.owned")).read().splitlines()[1:]
    return {l.split(" ", 3)[3]: l for l in lines}
visible = sorted(x for x in os.listdir(run) if not x.startswith("."))
for name, ref in refs.items():
    if all(content(run, f) == content(ref, f) for f in files):
        rec, ref_rec = record(run), record(ref)
        assert sorted(rec) == visible, f"{name}'s files, but the record lists {sorted(rec)}, the folder {visible}"
        assert visible == sorted(x for x in os.listdir(ref) if not x.startswith(".")), f"{name} with other files: {visible}"
        for f in files:  # (a part's JSON holds its seconds: only its options_hash is compared)
            assert rec[f] == ref_rec[f] or f.startswith("part-") and f.endswith(".json"), \
                f"{f}: record line {rec[f]!r}, {name}'s {ref_rec[f]!r}"
        print(name); sys.exit(0)
mixed = {f: [n for n, ref in refs.items() if content(run, f) == content(ref, f)] for f in files}
sys.exit(f"a mix of two sets: {mixed}")
PY
}

# clean DIR : no journal, no staging folder and no temporary left in DIR.
clean() {
    local left
    left=$(ls -A "$1" | grep -E '^\.maskbake-|\.tmp-|^\.maskbake\.commit$' || true)
    [ -z "$left" ] || fail "$1: left behind: $left"
}

# faults NAME BASE REF_A REF_B FILES -- CMD... : copies BASE to run and kills CMD at each step
# of each syscall class; after each kill checks state, compare (for C) and the next run of CMD
# (which must exit 0), then the final state B.
kills=0
faults() {
    local name=$1 base=$2 ref_a=$3 ref_b=$4
    shift 4
    local files=()
    while [ "$1" != -- ]; do files+=("$1"); shift; done
    shift
    for class in ${CLASSES:-rename renameat fsync unlinkat write}; do
        local n=1
        while :; do
            rm -rf run
            cp -a "$base" run
            local got # (the subshell keeps bash's "Killed" notice off stderr)
            got=$( (strace -f -o /dev/null -e trace="$class" -e inject="$class:signal=KILL:when=$n" "$@") >/dev/null 2>&1
                  echo $?)
            if [ "$got" -eq 0 ]; then # no kill: every step of this class was tried
                [ "$(state run "$ref_a" "$ref_b" "${files[@]}" 2>"$T/state.err")" = B ] ||
                    fail "$name: a run that got through left no whole new set"
                clean run
                break
            fi
            [ "$got" -eq 137 ] || fail "$name: $class #$n: exit $got, not killed"
            kills=$((kills + 1))
            local s
            s=$(state run "$ref_a" "$ref_b" "${files[@]}" 2>"$T/state.err")
            if [ "$s" = C ] && [ -n "${COMPARE:-}" ]; then # a reader finishes the commit first
                "$MASKBAKE" compare run "$ref_b" >"$T/cmp.out" 2>&1 ||
                    fail "$name: $class #$n: compare of the interrupted folder: $(cat "$T/cmp.out")"
                [ "$(state run "$ref_a" "$ref_b" "${files[@]}" 2>"$T/state.err")" = B ] ||
                    fail "$name: $class #$n: compare did not see the finished set"
            fi
            "$@" >"$T/next.out" 2>&1 || fail "$name: $class #$n (state $s): the next run: $(cat "$T/next.out")"
            [ "$(state run "$ref_a" "$ref_b" "${files[@]}" 2>"$T/state.err")" = B ] ||
                fail "$name: $class #$n (state $s): the next run did not leave the new set"
            [ "$s" = A ] && clean run # it committed, and swept what the killed run left
            n=$((n + 1))
        done
    done
}

# ---- a bake: A (--samples 4) replaced by B (--samples 8); the stamps name the folder "run"
BAKE=("$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --outputs mask,orm --quiet --progress none
      --out run)
"${BAKE[@]}" --samples 4 && mv run bakeA
"${BAKE[@]}" --samples 8 && mv run bakeB
"${BAKE[@]}" --samples 4 && mv run base
COMPARE=1 faults bake base bakeA bakeB mask.png orm.png stamp.json -- "${BAKE[@]}" --samples 8
bake_kills=$kills

# ---- a shard: part 1 of 2 of A replaced by B's, beside part 2
SHARD=("$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --outputs mask --quiet --progress none)
"${SHARD[@]}" --samples 4 --shard 1/2 --out run && "${SHARD[@]}" --samples 4 --shard 2/2 --out run && mv run partsA
cp -a partsA run && "${SHARD[@]}" --samples 8 --shard 1/2 --out run && mv run partsB
CLASSES="rename renameat fsync" faults shard partsA partsA partsB part-1-of-2.exr part-1-of-2.json part-2-of-2.exr \
    part-2-of-2.json -- "${SHARD[@]}" --samples 8 --shard 1/2 --out run

# ---- a merge: B's parts merged into a folder holding A's merge
rm -rf run
"${SHARD[@]}" --samples 8 --shard 1/2 --out pB && "${SHARD[@]}" --samples 8 --shard 2/2 --out pB
"$MASKBAKE" merge partsA/part-1-of-2.exr partsA/part-2-of-2.exr --out run --quiet && mv run mergeA
"$MASKBAKE" merge pB/part-1-of-2.exr pB/part-2-of-2.exr --out run --quiet && mv run mergeB
CLASSES="renameat unlinkat" faults merge mergeA mergeA mergeB mask.png -- \
    "$MASKBAKE" merge pB/part-1-of-2.exr pB/part-2-of-2.exr --out run --quiet

echo "killed $kills runs ($bake_kills bakes), each left a whole set or a journal the next run finished"
[ "$bake_kills" -ge 20 ] || fail "only $bake_kills kill points in a bake's commit: the injection did not reach it"
mb_finish
