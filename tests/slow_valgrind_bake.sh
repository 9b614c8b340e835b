#!/usr/bin/env bash
# slow_valgrind_bake.sh - `maskbake bake` end to end under Valgrind memcheck: fails on any
# invalid access, use of uninitialised memory, or definite/possible leak not in
# scripts/valgrind.supp. Skips (77) without valgrind or on a sanitized build.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
command -v valgrind >/dev/null 2>&1 || { echo "SKIP: valgrind is not installed"; exit 77; }
libs=$(ldd "$MASKBAKE" 2>/dev/null || true) # not a pipe into grep -q: pipefail would see SIGPIPE
if grep -q -E 'libasan|libubsan|libtsan' <<<"$libs"; then
    echo "SKIP: $MASKBAKE is built with sanitizers (MB_SANITIZE=ON)"; exit 77
fi
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch slow_valgrind_bake

mb_fixture well

# See tests/valgrind_hwy_shim.c: without it Valgrind 3.19 dies in libhwy before main on CPUs
# whose CPUID hides RDTSCP.
preload="${MB_VALGRIND_SHIM:-}"
vg=(valgrind --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite,possible
    --num-callers=40 --suppressions="$MB_SOURCE_DIR/scripts/valgrind.supp")

# vg_bake NAME ARGS... : one bake under memcheck; prints the Valgrind log when it fails.
vg_bake() {
    local name=$1; shift
    local rc=0
    LD_PRELOAD="$preload" "${vg[@]}" --log-file="$T/$name.vg" "$MASKBAKE" bake \
        --low "$W/low.obj" --high "$W/high.ply" --out "$T/$name" --quiet "$@" || rc=$?
    if [ "$rc" -ne 0 ]; then
        cat "$T/$name.vg" >&2
        fail "$name: exit $rc under valgrind (9 = memcheck errors)"
    fi
    grep -q 'ERROR SUMMARY: 0 errors' "$T/$name.vg" || { cat "$T/$name.vg" >&2; fail "$name: memcheck errors"; }
    for f in mask.png orm.png model.gltf model.bin report.json; do
        [ -s "$T/$name/$f" ] || [ "$f" = model.gltf ] || [ "$f" = model.bin ] || fail "$name: missing $f"
    done
    echo "$name: $(grep 'ERROR SUMMARY' "$T/$name.vg" | sed 's/^==[0-9]*== //')"
}

# The plain single-threaded bake, then one through the other paths: threads, supersampling,
# infinite padding, 16-bit output, the float channel maps and a GLB.
vg_bake plain --size 32 --samples 8 --threads 1
vg_bake wide --size 24x16 --samples 8 --threads 2 --supersample 2 --padding inf --depth 16 \
    --channels-exr --glb --floor
[ -s "$T/wide/model.glb" ] && [ -s "$T/wide/ao.exr" ] || fail "wide: missing model.glb or ao.exr"
[ -s "$T/plain/model.gltf" ] && [ -s "$T/plain/model.bin" ] || fail "plain: missing model.gltf/bin"
echo "slow_valgrind_bake: ok"
