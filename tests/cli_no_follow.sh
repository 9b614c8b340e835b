#!/usr/bin/env bash
# cli_no_follow.sh - no file of the user's is touched. A bake, a shard and a pack run once under
# strace to list every path they create in the output folder; then a symbolic link to a canary
# file is planted at each of those names (with the pid of the next run, which `exec` keeps) and
# the run repeated: no link is followed, the canary keeps its bytes. Links at the outputs' own
# names are refused without --force and replaced (not followed) with it. And a narrower rebake
# (bake, then --outputs mask, then the first bake again) needs no --force: the narrower one
# removes the maps it no longer writes, so nothing stale is left for compare to read.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_no_follow
mb_fixture well
cd "$T"
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" # LeakSanitizer cannot run under ptrace
BAKE=(bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --samples 4 --quiet --progress none)

# ---- a narrower rebake
expect 0 "$MASKBAKE" "${BAKE[@]}" --outputs mask,orm --out narrow
expect 0 "$MASKBAKE" "${BAKE[@]}" --outputs mask --out narrow
[ ! -e narrow/orm.png ] || fail "the narrower rebake left the first bake's orm.png behind"
grep -q orm.png narrow/report.json && fail "report.json of the narrower bake lists orm.png"
expect 0 "$MASKBAKE" "${BAKE[@]}" --outputs mask,orm --out narrow
[ -f narrow/orm.png ] || fail "the first bake again wrote no orm.png"
# ... but a stale map the user edited is theirs: left in place, and then protected.
expect 0 "$MASKBAKE" "${BAKE[@]}" --outputs mask,orm --out edited
printf 'edited' >> edited/orm.png
cp edited/orm.png orm.user
expect 0 "$MASKBAKE" "${BAKE[@]}" --outputs mask --out edited
cmp -s edited/orm.png orm.user || fail "the narrower rebake removed or changed a map the user edited"
expect 4 "$MASKBAKE" "${BAKE[@]}" --outputs mask,orm --out edited
cmp -s edited/orm.png orm.user || fail "a refused bake changed the user's orm.png"

command -v strace >/dev/null || { echo "strace is not installed: the planted-link checks are skipped"; exit 77; }

# created TRACE DIR : the names strace saw created directly in DIR (open with O_CREAT, mkdir,
# rename and link targets), one a line, with the traced process's pid written as @PID@.
created() {
    python3 - "$1" "$2" <<'PY'
import os, re, sys
trace, out = sys.argv[1], os.path.normpath(sys.argv[2])
pid = None
names = set()
for line in open(trace):
    m = re.match(r"(\d+)\s+(\w+)\((.*)", line)
    if not m:
        continue
    pid = pid or m.group(1)
    call, args = m.group(2), m.group(3)
    strings = re.findall(r'"((?:[^"\\]|\\.)*)"', args)
    if call in ("open", "openat", "creat") and "O_CREAT" in args or call == "mkdir":
        paths = strings[:1]
    elif call in ("rename", "link", "symlink"):
        paths = strings[1:2]
    elif call in ("renameat", "renameat2", "linkat"):  # relative to the folder's descriptor
        paths = [s if s.startswith("/") else os.path.join(out, s) for s in strings[1:2]]
    else:
        continue
    for p in paths:
        p = os.path.normpath(p)
        if os.path.dirname(p) == out:
            names.add(os.path.basename(p).replace(pid, "@PID@"))
for n in sorted(names):
    print(n)
PY
}

printf 'canary' > canary
# planted RUN DIR CMD... : runs CMD once under strace in a fresh DIR, then again in a fresh DIR
# holding a link to the canary at every name it created that holds its pid or is a temporary
# (the next run's pid put in), and checks the canary. Prints the names for the log.
planted() {
    local dir=$1
    shift
    rm -rf "$dir" && mkdir "$dir"
    strace -f -o "$T/trace" -e trace=open,openat,creat,mkdir,rename,renameat,renameat2,link,linkat,symlink "$@" \
        >"$T/out" 2>"$T/err" || { cat "$T/err" >&2; fail "$*: failed under strace"; }
    created "$T/trace" "$dir" > "$T/names"
    [ -s "$T/names" ] || fail "$*: strace saw nothing created in $dir"
    rm -rf "$dir" && mkdir "$dir"
    # the next run is this shell's pid after exec
    bash -c 'while read -r n; do
                 case "$n" in *@PID@*|*.tmp*) ln -s "$0/canary" "$1/${n//@PID@/$$}" ;; esac
             done < "$2"; shift 2; exec "$@"' "$T" "$dir" "$T/names" "$@" >"$T/out" 2>"$T/err" ||
        { cat "$T/err" >&2; fail "$*: failed with links planted at its temporary names"; }
    [ "$(cat canary)" = canary ] || fail "$*: a planted link was followed: the canary was written"
    echo "$*: $(tr '\n' ' ' < "$T/names")"
}

planted baked "$MASKBAKE" "${BAKE[@]}" --out baked
planted parts "$MASKBAKE" "${BAKE[@]}" --shard 1/2 --out parts
planted packed "$MASKBAKE" pack --r 1 --g 0.5 --b 0 --a 1 --size 8x8 -o packed/mask.png

# Links at the outputs' own names (and the record's): refused without --force, replaced with it.
rm -rf baked && mkdir baked
for n in mask.png report.json stamp.json .maskbake.owned; do
    ln -s "$T/canary" "baked/$n"
done
expect 4 "$MASKBAKE" "${BAKE[@]}" --out baked
[ "$(cat canary)" = canary ] || fail "a refused bake wrote through a link"
expect 0 "$MASKBAKE" "${BAKE[@]}" --out baked --force
[ "$(cat canary)" = canary ] || fail "bake --force wrote through a link"
for n in mask.png report.json stamp.json .maskbake.owned; do
    [ -f "baked/$n" ] && [ ! -L "baked/$n" ] || fail "baked/$n: the link was not replaced by the file"
done
# A link planted where the commit journal goes is not taken for one: refused, nothing followed.
ln -s "$T/canary" baked/.maskbake.commit
expect 4 "$MASKBAKE" "${BAKE[@]}" --out baked
grep -q maskbake.commit "$T/err" || fail "the refusal does not name the journal: $(cat "$T/err")"
[ "$(cat canary)" = canary ] || fail "a planted journal link was followed"
mb_finish
