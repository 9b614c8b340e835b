#!/usr/bin/env bash
# build_no_web.sh - the library and CLI configure and compile without web/'s npm packages: a copy
# of the source tree without web/node_modules configures (AUTO leaves report.html's 3D view out,
# with a warning saying why), generates no bundle step, and compiles report/report_html.c without
# it, warning-free. MB_REPORT_3D=ON there stops with a message naming what is missing.
# scripts/test-no-web.sh builds that copy whole and runs the report tests in it (CI runs it).
set -euo pipefail
: "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch build_no_web
src="$T/src"
mkdir -p "$src"
tar -C "$MB_SOURCE_DIR" --exclude='./build*' --exclude='./.git' --exclude=node_modules -cf - . | tar -C "$src" -xf -
[ ! -e "$src/web/node_modules" ] || fail "the copy still has web/node_modules"
cmake -S "$src" -B "$src/b" -DMB_BUILD_TESTS=OFF -DMB_BUILD_BENCH=OFF -DCMAKE_C_FLAGS=-Werror \
    >"$T/configure.log" 2>&1 || { cat "$T/configure.log" >&2; fail "configure without web/node_modules failed"; }
grep -q "report.html is built without its 3D view" "$T/configure.log" ||
    { cat "$T/configure.log" >&2; fail "configure did not say the 3D view is left out"; }
[ -f "$src/b/CMakeFiles/libmaskbake.dir/build.make" ] || fail "no libmaskbake target to look at in the copy's build"
! grep -q report_bundle "$src/b"/CMakeFiles/*/build.make || fail "the build still bundles web/report.js"
make -C "$src/b" report/report_html.c.o >"$T/make.log" 2>&1 ||
    { cat "$T/make.log" >&2; fail "report/report_html.c does not compile without the 3D view"; }
rc=0
cmake -S "$src" -B "$src/b-on" -DMB_BUILD_TESTS=OFF -DMB_BUILD_BENCH=OFF -DMB_REPORT_3D=ON \
    >"$T/on.log" 2>&1 || rc=$?
[ "$rc" -ne 0 ] && grep -q "MB_REPORT_3D=ON needs node and web/node_modules" "$T/on.log" ||
    { cat "$T/on.log" >&2; fail "MB_REPORT_3D=ON without web/node_modules did not stop with a message"; }
echo "configured and compiled report_html.c without web/node_modules"
