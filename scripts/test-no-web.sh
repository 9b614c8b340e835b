#!/usr/bin/env bash
# Builds maskbake from a copy of this tree without web/'s npm packages (as a farm node without
# Node.js would) and runs the report tests there: report.html says it has no 3D view, and the
# browser test is skipped. CI runs it after scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
work="${MB_NO_WEB_DIR:-build-no-web}"
rm -rf "$work"
mkdir -p "$work/src"
tar --exclude='./build*' --exclude='./.git' --exclude=node_modules -cf - . | tar -C "$work/src" -xf -
cmake -S "$work/src" -B "$work/build" -DMB_BUILD_BENCH=OFF >/dev/null
cmake --build "$work/build" -j "$(nproc)" --target maskbake maskbake-fixtures
ctest --test-dir "$work/build" --output-on-failure -R '^cli_report'
