#!/usr/bin/env bash
# cli_commit_faults.sh - a bake, a shard and a merge killed at every step of their output set's
# commit (maskbake/output.h). strace's fault injection (-e inject=SYSCALL:signal=KILL:when=N) kills
# the run at the Nth rename, renameat, fsync, unlinkat and write (a bake), rename, renameat,
# fsync and write (a shard), renameat, unlinkat, fsync and write (a merge), for N = 1, 2, ...
# until the run gets through. A kill at a write leaves a torn temporary where the kill at the
# rename that follows leaves a whole one, which the sweep and the roll-forward must treat alike
# (state A before the journal's rename, C after it). After each kill the folder holds the whole previous set (A) or the whole new set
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
# Every system call of a traced run is a ptrace stop, whatever -e trace= prints. In one malloc
# arena the thread that loads the OpenImageIO module grows no arena of its own by mprotect, 4 KB
# at a time (7,600 calls a bake, two thirds of its calls): a traced run costs 0.6 s of CPU
# instead of 1.1 s. The bytes a bake writes do not depend on it.
export MALLOC_ARENA_MAX=1

# state DIR REF_A REF_B FILES... : prints A, B or C (see above); fails on anything else. FILES
# are the deterministic files, compared by content with the references; a part's JSON is
# compared by its options_hash. The record must list exactly the visible files, and its lines
# for FILES must be the reference's. (In bash: it runs 2-3 times a kill, where a Python
# interpreter's start cost more than the checks.)
state() {
    local run=$1 ref name f ok
    shift
    local refs=("$1" "$2")
    shift 2
    if [ -e "$run/.maskbake.commit" ] || [ -L "$run/.maskbake.commit" ]; then echo C; return; fi
    for name in A B; do
        ref=${refs[0]}
        [ "$name" = A ] || ref=${refs[1]}
        ok=1
        for f in "$@"; do same_content "$run/$f" "$ref/$f" || { ok=0; break; }; done
        [ "$ok" = 1 ] || continue
        local rec visible
        rec=$(record_names "$run")
        visible=$(visible_names "$run")
        [ "$rec" = "$visible" ] || { echo "$name's files, but the record lists $rec, the folder $visible" >&2; return 1; }
        [ "$visible" = "$(visible_names "$ref")" ] || { echo "$name with other files: $visible" >&2; return 1; }
        for f in "$@"; do # (a part's JSON holds its seconds: only its options_hash is compared)
            case $f in part-*.json) continue ;; esac
            [ "$(record_line "$run" "$f")" = "$(record_line "$ref" "$f")" ] ||
                { echo "$f: record line $(record_line "$run" "$f"), $name's $(record_line "$ref" "$f")" >&2; return 1; }
        done
        echo "$name"
        return
    done
    echo "a mix of two sets:$(for f in "$@"; do printf ' %s:' "$f"; same_content "$run/$f" "${refs[0]}/$f" && printf A
        same_content "$run/$f" "${refs[1]}/$f" && printf B; done)" >&2
    return 1
}
# same_content X Y : both absent, or the same bytes (a part's JSON: the same options_hash)
same_content() {
    if [ ! -e "$1" ] || [ ! -e "$2" ]; then [ ! -e "$1" ] && [ ! -e "$2" ]; return; fi
    case $1 in
    */part-*.json) [ "$(grep -o '"options_hash": *"[^"]*"' "$1")" = "$(grep -o '"options_hash": *"[^"]*"' "$2")" ] ;;
    *) cmp -s "$1" "$2" ;;
    esac
}
record_names() { tail -n +2 "$1/.maskbake.owned" | cut -d' ' -f4- | LC_ALL=C sort; }
record_line() { awk -v f="$2" 'NR > 1 { n = $0; sub(/^[^ ]+ [^ ]+ [^ ]+ /, "", n); if (n == f) print }' "$1/.maskbake.owned"; }
visible_names() { (cd "$1" && ls -1 | LC_ALL=C sort); }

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
declare -A per_class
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
                    fail "$name: a run that got through left no whole new set: $(cat "$T/state.err")"
                clean run
                break
            fi
            [ "$got" -eq 137 ] || fail "$name: $class #$n: exit $got, not killed"
            kills=$((kills + 1))
            per_class[$name-$class]=$n
            local s
            s=$(state run "$ref_a" "$ref_b" "${files[@]}" 2>"$T/state.err") || fail "after the kill: $(cat "$T/state.err")"
            # A reader finishes the commit first: compare, at the first interrupted commit of each
            # class (the later ones of a class differ only in how far the roll-forward got, which
            # the next run's recovery covers at every point).
            if [ "$s" = C ] && [ -n "${COMPARE:-}" ] && [ "${compared:-}" != "$name-$class" ]; then
                compared=$name-$class
                "$MASKBAKE" compare run "$ref_b" >"$T/cmp.out" 2>&1 ||
                    fail "$name: $class #$n: compare of the interrupted folder: $(cat "$T/cmp.out")"
                [ "$(state run "$ref_a" "$ref_b" "${files[@]}" 2>"$T/state.err")" = B ] ||
                    fail "$name: $class #$n: compare did not see the finished set: $(cat "$T/state.err")"
            fi
            "$@" >"$T/next.out" 2>&1 || fail "$name: $class #$n (state $s): the next run: $(cat "$T/next.out")"
            [ "$(state run "$ref_a" "$ref_b" "${files[@]}" 2>"$T/state.err")" = B ] ||
                fail "$name: $class #$n (state $s): the next run did not leave the new set: $(cat "$T/state.err")"
            [ "$s" = A ] && clean run # it committed, and swept what the killed run left
            n=$((n + 1))
        done
    done
}

# ---- a bake: A (--samples 4) replaced by B (--samples 8); the stamps name the folder "run"
# One thread: the same bits (bakes are deterministic for any thread count), fewer calls to trace.
BAKE=("$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --outputs mask,orm --quiet --progress none
      --threads 1 --out run)
"${BAKE[@]}" --samples 4 && mv run bakeA
"${BAKE[@]}" --samples 8 && mv run bakeB
"${BAKE[@]}" --samples 4 && mv run base
COMPARE=1 faults bake base bakeA bakeB mask.png orm.png stamp.json -- "${BAKE[@]}" --samples 8
bake_kills=$kills

# ---- a shard: part 1 of 2 of A replaced by B's, beside part 2, which every kill leaves untouched.
SHARD=("$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --outputs mask --quiet --progress none
       --threads 1)
"${SHARD[@]}" --samples 4 --shard 1/2 --out run && "${SHARD[@]}" --samples 4 --shard 2/2 --out run && mv run partsA
cp -a partsA run && "${SHARD[@]}" --samples 8 --shard 1/2 --out run && mv run partsB
CLASSES="rename renameat fsync write" faults shard partsA partsA partsB part-1-of-2.exr part-1-of-2.json part-2-of-2.exr \
    part-2-of-2.json -- "${SHARD[@]}" --samples 8 --shard 1/2 --out run

# ---- a merge: B's parts merged into a folder holding A's merge
rm -rf run
"${SHARD[@]}" --samples 8 --shard 1/2 --out pB && "${SHARD[@]}" --samples 8 --shard 2/2 --out pB
"$MASKBAKE" merge partsA/part-1-of-2.exr partsA/part-2-of-2.exr --out run --quiet && mv run mergeA
"$MASKBAKE" merge pB/part-1-of-2.exr pB/part-2-of-2.exr --out run --quiet && mv run mergeB
CLASSES="renameat unlinkat fsync write" faults merge mergeA mergeA mergeB mask.png -- \
    "$MASKBAKE" merge pB/part-1-of-2.exr pB/part-2-of-2.exr --out run --quiet

echo "killed $kills runs ($bake_kills bakes), each left a whole set or a journal the next run finished:"
for k in "${!per_class[@]}"; do echo "  $k: ${per_class[$k]}"; done | sort
[ "$bake_kills" -ge 20 ] || fail "only $bake_kills kill points in a bake's commit: the injection did not reach it"
mb_finish
