#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: install, build, and run the whole default test suite
# (unit + integration labels; the slow label and benchmarks have their own commands), after the
# report tests of the same tree built without web/'s npm packages (scripts/test-no-web.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
bash scripts/test-no-web.sh
build_dir="${MB_BUILD_DIR:-build}"
ctest --test-dir "$build_dir" --output-on-failure -j 2 -LE slow "$@"
