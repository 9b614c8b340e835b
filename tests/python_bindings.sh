#!/usr/bin/env bash
# python_bindings.sh - the maskbake Python module (python/), as a user installs it: the library
# installed with `cmake --install` into a temporary prefix, the module installed by pip from the
# source tree (--no-build-isolation --no-index: only what is installed) into a fresh venv, found
# through pkg-config. tests/python_bindings.py then checks the ctypes mirror of every struct
# against the installed maskbake.h (offsets and sizes, compiled), and bakes: AO of an open plane
# is exactly 1 on every covered texel; the well's planes equal the CLI's EXR output bit for bit,
# from paths and from NumPy meshes; errors raise with the library's message.
# Skipped (exit 77) when no python3 here has numpy, setuptools, wheel and venv (scripts/setup.sh
# installs Debian's python3-numpy, python3-setuptools, python3-wheel, python3-venv).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}" "${MB_BUILD_DIR:?}" "${MB_FIXTURES_BIN:?}" "${CMAKE_COMMAND:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
py=""
for candidate in python3 /usr/bin/python3; do
    if command -v "$candidate" >/dev/null &&
        "$candidate" -c 'import numpy, setuptools, wheel, venv, ensurepip' 2>/dev/null; then
        py=$candidate
        break
    fi
done
if [ -z "$py" ]; then
    echo "SKIP: no python3 with numpy, setuptools, wheel and venv (scripts/setup.sh installs them)"
    exit 77
fi
mb_scratch python_bindings
outside=$(mktemp -d "${TMPDIR:-/tmp}/mb_python.XXXXXX")
trap 'rc=$?; rm -rf "$outside"; mb_cleanup $rc' EXIT
P="$outside/prefix"
"$CMAKE_COMMAND" --install "$MB_BUILD_DIR" --prefix "$P" >"$T/install.log" || fail "cmake --install failed"
pc=$(dirname "$(find "$P" -name maskbake.pc)")
"$py" -m venv --system-site-packages "$outside/venv" || fail "$py -m venv failed"
# pip builds in the tree it is given: a copy keeps build/ and *.egg-info out of the sources.
cp -r "$MB_SOURCE_DIR/python" "$T/python-src"
"$outside/venv/bin/python" -m pip install --no-build-isolation --no-index --no-deps --quiet "$T/python-src" \
    >"$T/pip.log" 2>&1 || { cat "$T/pip.log" >&2; fail "pip install of python/ failed"; }
mb_fixture well
"$MB_FIXTURES_BIN" plane "$T/plane" >/dev/null
expect 0 "$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --out "$T/cli" --size 32 --samples 32 --seed 3 \
    --metallic 0 --outputs mask --channels-exr --quiet
# A sanitizer build (scripts/sanitize.sh): the interpreter is not instrumented, so the runtime
# the library needs is preloaded, and LeakSanitizer, which would count the interpreter's own
# allocations at exit, is off for it.
asan=()
[ -z "${MB_ASAN_PRELOAD:-}" ] || asan=(LD_PRELOAD="$MB_ASAN_PRELOAD" ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0")
(cd "$T" && env -u MASKBAKE_LIBRARY -u MASKBAKE_OIIO_MODULE PKG_CONFIG_PATH="$pc" "${asan[@]}" \
    "$outside/venv/bin/python" "$MB_SOURCE_DIR/tests/python_bindings.py" "$P/include" "$W" "$T/plane" "$T/cli") ||
    fail "tests/python_bindings.py failed"
