#!/usr/bin/env bash
# Builds maskbake with AddressSanitizer + UndefinedBehaviorSanitizer (Debug) into build-asan/
# (or $MB_BUILD_DIR) and runs the default test suite (-LE slow) under them. Exits non-zero when
# a test fails or when any sanitizer report (error, UB or leak) was written, even by a process
# whose failure a test script expected: ASan/LSan reports go to log files checked at the end,
# and UBSan aborts the process (exit 134).
# Extra arguments go to ctest (e.g. -R bake_). Bounded: MB_SANITIZE_TIMEOUT seconds (default 840).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build_dir="${MB_BUILD_DIR:-build-asan}"
case "$build_dir" in /*) ;; *) build_dir="$root/$build_dir" ;; esac
budget="${MB_SANITIZE_TIMEOUT:-840}"
start=$SECONDS

cmake -S . -B "$build_dir" -DMB_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug -DMB_BUILD_BENCH=OFF >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
echo "sanitize: built in $((SECONDS - start)) s"

logs="$build_dir/sanitizer-logs"
rm -rf "$logs"
mkdir -p "$logs"
# ASan and LSan write one file per reporting process (log_path: <prefix>.<pid>), so that no
# report can hide in a test that expects a non-zero exit. UBSan ignores log_path when it runs
# inside ASan (GCC): it reports on stderr and then aborts (exit 134, which no test expects).
# The LSan suppressions name third-party libraries only.
# intercept_tls_get_addr=0: OpenImageIO's libraries are dlopen'd (pack/image_module.c), so their
# TLS is dynamic, and the __tls_get_addr interceptor of GCC 12's runtime mistakes some of those
# blocks for a pre-2.25 glibc header: LeakSanitizer's tracer then dies on a bogus range ("Tracer
# caught signal 11", google/sanitizers#1322). Off, LSan does not scan dynamic TLS for pointers.
# new_delete_type_mismatch=0: OpenImageIO 2.4's TextureSystem::destroy deletes the 184-byte
# object TextureSystem::create made through its 1-byte base class (inside libOpenImageIO, with
# maskbake's create/destroy pair in pack/image_oiio.cpp), which ASan reports on every bake that
# reads a texture.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:intercept_tls_get_addr=0:new_delete_type_mismatch=0:log_path=$logs/asan:${MB_ASAN_EXTRA:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:abort_on_error=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
# Programs the tests build or run against the installed library without the sanitizer (the
# package test's examples, the Python interpreter) need the ASan runtime loaded first.
export MB_ASAN_PRELOAD="$(${CC:-gcc} -print-file-name=libasan.so)"
# OpenMP worker threads would otherwise spin after each parallel region and slow ASan runs.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"

left=$((budget - (SECONDS - start)))
[ "$left" -gt 60 ] || { echo "sanitize: no time left for the tests" >&2; exit 1; }
status=0
timeout --signal=TERM --kill-after=30 "$left" \
    ctest --test-dir "$build_dir" --output-on-failure -j 2 -LE slow --timeout 600 "$@" || status=$?

reports=$(find "$logs" -type f -size +0 | sort)
if [ -n "$reports" ]; then
    for f in $reports; do
        echo "=== sanitizer report: $f" >&2
        cat "$f" >&2
    done
    echo "sanitize: FAILED: $(echo "$reports" | wc -l) sanitizer report(s)" >&2
    [ "$status" -ne 0 ] || status=1
fi
[ "$status" -eq 124 ] && echo "sanitize: FAILED: over the ${budget} s budget" >&2
echo "sanitize: total $((SECONDS - start)) s, exit $status"
exit "$status"
