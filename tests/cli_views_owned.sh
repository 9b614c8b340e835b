#!/usr/bin/env bash
# cli_views_owned.sh - `maskbake preview` and `maskbake report` redraw preview.png and
# report.html of a bake folder through its output set (maskbake/output.h's stage), so the
# folder's record (.maskbake.owned) keeps listing what is there: a later `bake --skip-unchanged`
# is still up to date, a rebake is not refused (exit 4) over the redrawn files, and a narrower
# rebake removes a sheet drawn for the bake it replaces, as it removes its other stale files.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-views-owned
mb_fixture well
cd "$T"
BAKE=("$MASKBAKE" bake --low "$W/low.obj" --high "$W/high.ply" --size 32 --samples 2 --metallic 0 --progress none)
# listed NAME DIR : NAME's line in DIR's record, empty when it does not list it
listed() { grep -E "^[^ ]+ [0-9a-f]{16} [0-9]+ $1\$" "$2/.maskbake.owned" || true; }

# A bake with its page; the page and sheet redrawn (other bytes: another tile size); then the
# same bake with --skip-unchanged is up to date, each time.
"${BAKE[@]}" --out v --report-html --skip-unchanged --quiet 2>/dev/null
page=$(listed report.html v)
expect 0 "$MASKBAKE" report v --tile 100
[ "$(listed report.html v)" != "$page" ] || fail "report: the record still lists the page the bake wrote"
grep -q "^bake .* preview.png\$" v/.maskbake.owned || fail "report: the sheet is not the bake's: $(cat v/.maskbake.owned)"
expect 0 "${BAKE[@]}" --out v --report-html --skip-unchanged
grep -q "is up to date" "$T/out" || fail "after maskbake report, --skip-unchanged rebaked: $(cat "$T/out")"
expect 0 "$MASKBAKE" preview v --tile 90
expect 0 "${BAKE[@]}" --out v --report-html --skip-unchanged
grep -q "is up to date" "$T/out" || fail "after maskbake preview, --skip-unchanged rebaked: $(cat "$T/out")"
# Another bake over them without --force.
expect 0 "${BAKE[@]}" --out v --report-html --samples 3

# A bake without a sheet; maskbake preview draws one, of the bake's set; a rebake without
# --preview removes it (a sheet of the maps it replaced), one with --preview replaces it.
"${BAKE[@]}" --out w --quiet 2>/dev/null
expect 0 "$MASKBAKE" preview w
grep -q "^bake .* preview.png\$" w/.maskbake.owned || fail "preview: the sheet is not recorded: $(cat w/.maskbake.owned)"
expect 0 "${BAKE[@]}" --out w --samples 3
[ ! -e w/preview.png ] || fail "a rebake left the sheet of the bake it replaced"
expect 0 "$MASKBAKE" preview w
expect 0 "${BAKE[@]}" --out w --preview

# A sheet drawn elsewhere (--out in another folder) is recorded there, in a set of its own; a
# user's file there is refused without --force and kept, and replaced with it.
mkdir -p sheets
expect 0 "$MASKBAKE" preview w --out sheets/w.png
grep -q "^preview .* w.png\$" sheets/.maskbake.owned || fail "preview --out: not recorded: $(cat sheets/.maskbake.owned)"
echo mine >sheets/mine.png
expect 4 "$MASKBAKE" preview w --out sheets/mine.png
[ "$(cat sheets/mine.png)" = mine ] || fail "preview replaced a user's file"
expect 0 "$MASKBAKE" preview w --out sheets/mine.png --force
ls -A w sheets | grep -E '^\.maskbake-|\.tmp-' && fail "a staging folder or temporary was left"
echo "cli_views_owned: ok"
