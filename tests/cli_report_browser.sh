#!/usr/bin/env bash
# cli_report_browser.sh - a bake's report.html in headless Chromium (web/test_report.mjs): served
# on localhost and opened from file:// with every outside request refused; no console errors,
# a 3D canvas that is not blank, AO only changes the picture, the figures equal report.json's.
# A build without the 3D view (no web/ packages: MB_REPORT_3D=0) or without playwright-core skips
# (exit 77) saying so; chromium missing where the rest is there is a failure (scripts/setup.sh
# installs Debian's chromium).
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
if [ "${MB_REPORT_3D:-1}" != 1 ]; then
    echo "SKIP: this maskbake is built without report.html's 3D view (no web/node_modules at build time)"
    exit 77
fi
if [ ! -d "$MB_SOURCE_DIR/web/node_modules/playwright-core" ] || ! command -v node >/dev/null; then
    echo "SKIP: no node or no playwright-core in web/node_modules (scripts/setup.sh installs them)"
    exit 77
fi
mb_scratch cli_report_browser
D="$MB_SOURCE_DIR/fixtures/demo"
[ -x "${MB_CHROMIUM:-/usr/bin/chromium}" ] || fail "no chromium at ${MB_CHROMIUM:-/usr/bin/chromium}: run scripts/setup.sh"
expect 0 "$MASKBAKE" bake --low "$D/low.obj" --high "$D/high.ply" --out "$T/page" --size 128 --samples 16 \
    --metallic 0 --smoothness "normal-variance" --report-html --quiet
# The same as one model.glb (its textures beside it, embedded as well).
expect 0 "$MASKBAKE" bake --low "$D/low.obj" --high "$D/high.ply" --out "$T/glb" --size 64 --samples 8 \
    --metallic 1 --smoothness 0.8 --glb --report-html --quiet
# Chromium writes its profile and crash files under HOME; keep them in the scratch folder. The
# time limit only guards against a hang: on a loaded 2-core machine one page took over 80 s.
for page in page glb; do
    HOME="$T" timeout 200 node "$MB_SOURCE_DIR/web/test_report.mjs" "$T/$page" || fail "$page/report.html failed in Chromium"
done
