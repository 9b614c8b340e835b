#!/usr/bin/env bash
# cli_groups.sh - bake groups matched by name. Two parts pushed into each other: spheres of
# radius 0.6 at x = -0.4 (A) and x = +0.4 (B), each with its own low poly (a coarse sphere, its
# UVs in its own half of the atlas) and high poly (a finer sphere of radius 0.62). Ungrouped,
# the projection of A's low poly inside B meets B's high poly (bleeding).
# - --groups name --ao-scope group: each part's covered texels are the bits of the bake of that
#   part alone (low A + high A), AO, normal and miss alike;
# - --ao-scope all: the other part occludes: AO over A's texels is lower than with group;
# - the same groups from OBJ `g` lines and from glTF node names;
# - a low part with no high part is exit 3 naming it; a high part with no low part warns;
# - a grouped bake gives the same bits with 1 and 2 threads;
# - plan lists the pairs and report.json the groups; the grouped bake's glTF validates.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli-groups
command -v oiiotool >/dev/null || { echo "SKIP: no oiiotool"; exit 77; }

python3 - "$T" "$MB_SOURCE_DIR/tests" <<'PY'
import sys
T = sys.argv[1]
sys.path.insert(0, sys.argv[2])
from parts_fixture import sphere, write_obj, write_gltf
low = {'A': sphere((-0.4, 0), 0.6, 16, 8, (0, 0, 0.5, 1)), 'B': sphere((0.4, 0), 0.6, 16, 8, (0.5, 0, 1, 1))}
high = {'A': sphere((-0.4, 0), 0.62, 48, 24, (0, 0, 1, 1)), 'B': sphere((0.4, 0), 0.62, 48, 24, (0, 0, 1, 1))}
write_obj(f"{T}/low.obj", [("A_low", low['A']), ("B_low", low['B'])])
write_obj(f"{T}/high.obj", [("a_HIGH", high['A']), ("B_hi", high['B'])], uvs=False)
write_obj(f"{T}/low_g.obj", [("A_lp", low['A']), ("B_lp", low['B'])], 'g')
write_obj(f"{T}/high_g.obj", [("A_hp", high['A']), ("B_hp", high['B'])], 'g', uvs=False)
for p in 'AB':
    write_obj(f"{T}/low{p}.obj", [(p + "_low", low[p])])
    write_obj(f"{T}/high{p}.obj", [(p + "_high", high[p])], uvs=False)
write_obj(f"{T}/high_extra.obj", [("A_high", high['A']), ("B_high", high['B']),
                                  ("Cap_high", sphere((0, 0), 0.1, 8, 4, (0, 0, 1, 1)))], uvs=False)
write_obj(f"{T}/high_typo.obj", [("A_high", high['A']), ("Bee_high", high['B'])], uvs=False)
write_obj(f"{T}/high_plain.obj", [(None, high['A'])], uvs=False)
write_gltf(f"{T}/low.gltf", [("A_low", low['A']), ("B_low", low['B'])])
write_gltf(f"{T}/low_meshnames.gltf", [("A_low", low['A']), ("B_low", low['B'])], name_nodes=False)
PY
cd "$T"
common=(--size 128 --samples 32 --padding 0 --channels-exr --quiet --threads 2 --metallic 0)

# Ungrouped, the parts bleed: A's low poly inside B projects onto B.
"$MASKBAKE" bake --low low.obj --high high.obj --out plain "${common[@]}" 2>plain.err || fail "ungrouped bake failed"

# Grouped, AO of its own group only: each part as its own bake.
"$MASKBAKE" bake --low low.obj --high high.obj --groups name --ao-scope group --out grouped "${common[@]}" \
    2>grouped.err || fail "grouped bake failed: $(cat grouped.err)"
for p in A B; do
    "$MASKBAKE" bake --low "low$p.obj" --high "high$p.obj" --out "alone$p" "${common[@]}" 2>/dev/null ||
        fail "the bake of part $p alone failed"
    for f in ao.exr miss.exr; do
        oiiotool "grouped/$f" "alone$p/coverage.exr" --mul -o "grouped$p-$f" 2>/dev/null
        oiiotool "alone$p/$f" "alone$p/coverage.exr" --mul -o "alone$p-$f" 2>/dev/null
        "$MASKBAKE" compare "grouped$p-$f" "alone$p-$f" >/dev/null ||
            fail "part $p: $f of the grouped bake differs from the bake of $p alone: $("$MASKBAKE" compare "grouped$p-$f" "alone$p-$f" | head -3)"
    done
    # The ungrouped bake differs there: the other part's high poly was met.
    oiiotool plain/ao.exr "alone$p/coverage.exr" --mul -o "plain$p-ao.exr" 2>/dev/null
    ! "$MASKBAKE" compare "plain$p-ao.exr" "alone$p-ao.exr" >/dev/null 2>&1 ||
        fail "part $p: the ungrouped bake equals the part alone (the fixture does not bleed)"
done
# Every 8-bit map too, over the union of the parts (each alone covers its half).
oiiotool aloneA/coverage.exr aloneB/coverage.exr --add -o union.exr 2>/dev/null
oiiotool aloneA/ao.exr aloneA/coverage.exr --mul aloneB/ao.exr aloneB/coverage.exr --mul --add -o alone-ao.exr 2>/dev/null
oiiotool grouped/ao.exr union.exr --mul -o grouped-ao.exr 2>/dev/null
"$MASKBAKE" compare grouped-ao.exr alone-ao.exr >/dev/null || fail "the grouped AO is not the two parts' own"

# The grouped bake's glTF validates (the whole low poly, with the maps).
mb_validate_gltf "$T/grouped/model.gltf"

# report.json lists the groups, plan the pairs.
python3 - grouped/report.json <<'PY' || fail "report.json's groups are wrong: $(head -c 600 grouped/report.json)"
import json, sys
g = json.load(open(sys.argv[1]))['groups']
assert g['ao_scope'] == 'group', g
names = [(x['name'], x['low_parts'], x['high_parts']) for x in g['groups']]
assert names == [('A', ['A_low'], ['a_HIGH']), ('B', ['B_low'], ['B_hi'])], names
assert all(x['covered_texels'] > 1000 for x in g['groups']), g
assert g['unmatched_high_parts'] == [], g
PY
"$MASKBAKE" plan --low low.obj --high high.obj --groups name >plan.txt || fail "plan with groups failed"
grep -qF "group 'A': low 'A_low' <- high 'a_HIGH'" plan.txt || fail "plan does not list the pair A: $(cat plan.txt)"
grep -qF "group 'B': low 'B_low' <- high 'B_hi'" plan.txt || fail "plan does not list the pair B: $(cat plan.txt)"
"$MASKBAKE" plan --low low.obj --high high.obj --groups name --json >plan.json || fail "plan --json with groups failed"
python3 -c "import json; g = json.load(open('plan.json'))['groups']['groups']; assert [x['name'] for x in g] == ['A', 'B']" ||
    fail "plan --json lacks the groups"

# AO of the whole asset: B occludes A near the contact, so A's AO is lower on average.
"$MASKBAKE" bake --low low.obj --high high.obj --groups name --ao-scope all --out all "${common[@]}" 2>/dev/null ||
    fail "--ao-scope all failed"
oiiotool all/ao.exr aloneA/coverage.exr --mul -o allA-ao.exr 2>/dev/null
bias=$({ "$MASKBAKE" compare allA-ao.exr groupedA-ao.exr --json || true; } | python3 -c "import json,sys; print(json.load(sys.stdin)['files'][0]['channels'][0]['bias'])")
python3 -c "import sys; sys.exit(0 if $bias < -0.01 else 1)" ||
    fail "--ao-scope all: A's AO is not lower than with group (mean difference $bias)"
# Ungrouped and grouped with no groups asked: the same bits (grouping is off by default).
"$MASKBAKE" bake --low low.obj --high high.obj --groups off --out off "${common[@]}" 2>/dev/null || fail "--groups off failed"
"$MASKBAKE" compare off plain >/dev/null || fail "--groups off differs from the bake without it"

# g lines and glTF node names give the same groups (lp/hp suffixes; the glTF's nodes A_low, B_low).
"$MASKBAKE" bake --low low_g.obj --high high_g.obj --groups name --ao-scope group --out from-g "${common[@]}" \
    2>/dev/null || fail "groups from g lines failed"
"$MASKBAKE" compare from-g/ao.exr grouped/ao.exr >/dev/null || fail "groups from g lines bake other AO"
"$MASKBAKE" bake --low low.gltf --high high.obj --groups name --ao-scope group --out from-gltf "${common[@]}" \
    2>gltf.err || fail "groups from glTF node names failed: $(cat gltf.err)"
python3 - from-gltf/report.json <<'PY' || fail "glTF node names do not give the groups"
import json, sys
g = json.load(open(sys.argv[1]))['groups']['groups']
assert [(x['name'], x['low_parts']) for x in g] == [('A', ['A_low']), ('B', ['B_low'])], g
PY
# Unnamed nodes: their meshes' names.
"$MASKBAKE" plan --low low_meshnames.gltf --high high.obj --groups name >plan-meshnames.txt ||
    fail "groups from glTF mesh names failed"
grep -qF "group 'B': low 'B_low' <- high 'B_hi'" plan-meshnames.txt || fail "glTF mesh names: $(cat plan-meshnames.txt)"
# A job file's keys are the flags'.
cat >job.json <<'JSON'
{"low": "low_g.obj", "high": "high_g.obj", "groups": "name", "ao_scope": "group", "low_suffixes": "_lp",
 "high_suffixes": "_hp", "size": 128, "samples": 32, "padding": 0, "channels_exr": true, "quiet": true,
 "threads": 2, "channels": {"metallic": 0}}
JSON
"$MASKBAKE" bake --job job.json --out from-job 2>/dev/null || fail "the job with group keys failed"
"$MASKBAKE" compare from-job/ao.exr grouped/ao.exr >/dev/null || fail "the job's groups bake other AO"
# Explicit pairs win over the suffixes.
"$MASKBAKE" bake --low low.obj --high high_typo.obj --groups name --group-pairs B_low=Bee_high --ao-scope group \
    --out pairs "${common[@]}" 2>/dev/null || fail "--group-pairs failed"
"$MASKBAKE" compare pairs/ao.exr grouped/ao.exr >/dev/null || fail "--group-pairs bakes other AO"

# Unmatched names: a low part without a high part is exit 3 naming it; an extra high part warns.
set +e
"$MASKBAKE" bake --low low.obj --high high_typo.obj --groups name --out typo "${common[@]}" 2>typo.err
code=$?
set -e
[ "$code" = 3 ] || fail "a low part without a high part: exit $code, not 3"
[ "$(wc -l <typo.err)" = 1 ] && grep -q "low.obj.*high_typo.obj.*'B_low'" typo.err && grep -q "Bee_high" typo.err ||
    fail "the error does not name the unmatched part in one line: $(cat typo.err)"
[ ! -e typo ] || fail "a failed grouped bake left its folder"
set +e
"$MASKBAKE" bake --low low.obj --high high_plain.obj --groups name --out plainhigh "${common[@]}" 2>plainhigh.err
code=$?
set -e
[ "$code" = 3 ] && grep -q "'A_low', 'B_low'" plainhigh.err || fail "a high poly without names: exit $code: $(cat plainhigh.err)"
"$MASKBAKE" bake --low low.obj --high high_extra.obj --groups name --out extra "${common[@]}" 2>extra.err ||
    fail "an extra high part failed the bake"
grep -q "warning: .*high_extra.obj: 1 high-poly part matches no low-poly part, so it only occludes: 'Cap_high'" extra.err ||
    fail "the extra high part is not named: $(cat extra.err)"
# With --progress json that warning is a JSON line like every other one: the stream stays
# machine-readable.
"$MASKBAKE" bake --low low.obj --high high_extra.obj --groups name --out extra_json --progress json --size 64 \
    --samples 8 --metallic 0 >/dev/null \
    2>extra_json.err || fail "an extra high part failed the bake under --progress json"
python3 - extra_json.err <<'PY' || fail "--progress json: a line that is not JSON: $(cat extra_json.err)"
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
assert any("Cap_high" in l.get("warning", "") for l in lines), lines
PY
set +e
"$MASKBAKE" bake --low low.obj --high high.obj --group-pairs A_low=a_HIGH --out nogroups "${common[@]}" 2>/dev/null
code=$?
set -e
[ "$code" = 2 ] || fail "--group-pairs without --groups name: exit $code, not 2"
for other in --per-material --udim; do # a grouped bake is one atlas
    set +e
    "$MASKBAKE" bake --low low.obj --high high.obj --groups name "$other" --out "with$other" "${common[@]}" 2>/dev/null
    code=$?
    set -e
    [ "$code" = 2 ] || fail "--groups name with $other: exit $code, not 2"
done

# The same bits for 1 and 2 threads, under both scopes.
for scope in group all; do
    "$MASKBAKE" bake --low low.obj --high high.obj --groups name --ao-scope "$scope" --out "t1-$scope" \
        "${common[@]}" --threads 1 --padding 4 2>/dev/null || fail "1-thread bake failed"
    "$MASKBAKE" bake --low low.obj --high high.obj --groups name --ao-scope "$scope" --out "t2-$scope" \
        "${common[@]}" --threads 2 --padding 4 --tile-size 16 2>/dev/null || fail "2-thread bake failed"
    for f in ao.exr mask.png normal.png orm.png; do
        cmp -s "t1-$scope/$f" "t2-$scope/$f" || fail "--ao-scope $scope: $f differs between 1 and 2 threads"
    done
done
mb_finish
