#!/usr/bin/env bash
# cli_defaults.sh - every default that a command's --help shows is the one the program uses.
# `maskbake bake --help` (and plan's, the same table) ends an option's text with "[default]":
# - a literal default (a number, a choice, a source, a list) is given explicitly in one bake and
#   left out in another: the two write the same bytes and the same report.json (timings aside),
#   and the report's resolved options (what plan.c resolves for a zeroed mb_bake_options) hold
#   the help's value; `plan --json` resolves the size the same way with and without it;
# - a descriptive default ("[5% of the low poly's bbox diagonal]", "[all cores]", ...) has its
#   own check below, and a new one without a check fails the test.
# preview's and report's "[N]" defaults, pack's and info's "(default X)" are checked the same way.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_FIXTURES_BIN:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_defaults
cd "$T"
"$MB_FIXTURES_BIN" well . >/dev/null
"$MB_FIXTURES_BIN" two-materials materials --format glb >/dev/null

"$MASKBAKE" bake --help >bake-help.txt
"$MASKBAKE" plan --help >plan-help.txt

# help_defaults FILE : "flag<TAB>default" for every option of a --help text whose text ends
# with "[default]" (the default may be on a continuation line of the option).
help_defaults() {
    python3 - "$1" <<'EOF'
import re, sys
flag = None
for line in open(sys.argv[1]):
    m = re.match(r'^  (--[a-z][a-z0-9-]*)', line)
    if m:
        flag = m.group(1)
    elif not line.startswith('   '):
        flag = None
    d = re.search(r'\[([^\[\]]+)\]\s*$', line)
    if flag and d:
        print(f"{flag}\t{d.group(1)}")
        flag = None
EOF
}
help_defaults bake-help.txt >bake-defaults.tsv
help_defaults plan-help.txt >plan-defaults.tsv
n=$(wc -l <bake-defaults.tsv)
[ "$n" -ge 30 ] || fail "found only $n [default]s in maskbake bake --help"

# The defaults that are not a value to pass, each checked on its own below.
DESCRIPTIVE='--low|required
--out|required by bake
--cage|none
--quality|none: 64 samples
--ao-error|off: fixed count
--ao-distance|10% of the high poly'"'"'s bbox diagonal
--ray-front|5% of the low poly'"'"'s bbox diagonal
--ray-back|5% of the low poly'"'"'s bbox diagonal
--footprint-samples|normal-variance only: 16, 1024 where they spread
--thickness-distance|10% of the high poly'"'"'s bbox diagonal
--height-range|the bake'"'"'s own
--id-source|material, else part
--threads|all cores
--shard|off
--material|all
--group-pairs|none
--base-smoothness|1 - the high poly'"'"'s material roughness, 0.5 without one'
# Literal defaults that need another flag to be given (checked in the adaptive pair below), and
# the size, which the plan resolves (bakes below run at 64 x 64).
SEPARATE='--samples-min --samples-max --size'

explicit=()
plan_explicit=()
while IFS=$'\t' read -r flag value; do
    if grep -qxF -e "$flag|$value" <<<"$DESCRIPTIVE"; then
        continue
    fi
    if grep -q -e "^$flag|" <<<"$DESCRIPTIVE"; then
        fail "$flag: --help says [$value], which this test does not check (update its check)"
        continue
    fi
    case " $SEPARATE " in *" $flag "*) continue ;; esac
    # --metallic given (at its default) silences the note that it was not given; report.json's
    # resolved channels check its value below.
    [ "$flag" = --metallic ] && continue
    explicit+=("$flag" "$value")
    if grep -qxF -e "$flag	$value" plan-defaults.tsv; then
        plan_explicit+=("$flag" "$value")
    fi
done <bake-defaults.tsv
[ "${#explicit[@]}" -ge 40 ] || fail "only $((${#explicit[@]} / 2)) literal defaults to give"

# Every descriptive default is still shown (a help line reworded would silently skip a check).
while IFS='|' read -r flag value; do
    grep -qxF -e "$flag	$value" bake-defaults.tsv || fail "$flag: --help no longer shows [$value]"
done <<<"$DESCRIPTIVE"
# plan's help shows the same defaults for the options it has.
while IFS=$'\t' read -r flag value; do
    grep -qxF -e "$flag	$value" bake-defaults.tsv || fail "plan --help: $flag [$value] differs from bake --help"
done <plan-defaults.tsv

# The other places that state these defaults: maskbake.h's "0 -> X" on mb_bake_options and the
# option list of docs/bake.md ("`--samples N` (64)", "(default 2048; ...)").
python3 - bake-defaults.tsv "$MB_SOURCE_DIR/include/maskbake.h" "$MB_SOURCE_DIR/docs/bake.md" <<'EOF' ||
import re, sys
defaults = dict(l.rstrip('\n').split('\t') for l in open(sys.argv[1]))
bad = 0
header = open(sys.argv[2]).read()
body = re.search(r'typedef struct mb_bake_options \{(.*?)\} mb_bake_options;', header, re.S).group(1)
fields = {'width': '--size', 'samples': '--samples', 'ao_distance': '--ao-distance',
          'ray_front': '--ray-front', 'ray_back': '--ray-back', 'supersample': '--supersample',
          'padding': '--padding', 'sampler': '--sampler', 'samples_min': '--samples-min',
          'samples_max': '--samples-max', 'threads': '--threads', 'tile_size': '--tile-size',
          'backface': '--backface', 'projection': '--projection', 'bvh': '--bvh'}
for field, flag in fields.items():
    m = re.search(r'\b' + field + r'\b[^;]*;\s*/\*[^*]*?0 -> ([^;*]+?)\s*(?:;|\*/)', body)
    if not m:
        print(f"maskbake.h: mb_bake_options.{field} states no '0 -> default'", file=sys.stderr); bad = 1; continue
    said = m.group(1).strip()
    if said.startswith('MB_'):
        said = said.split('_', 2)[2].lower().replace('_', '-')
    if said != defaults[flag]:
        print(f"maskbake.h: {field}: 0 -> {said}, --help {flag} [{defaults[flag]}]", file=sys.stderr); bad = 1
doc = open(sys.argv[3]).read()
doc = doc[doc.index('Options (`maskbake bake --help`'):doc.index('## Channel sources')].replace('\n  ', ' ')
for m in re.finditer(r'`(--[a-z-]+)(?: [^`]*)?` \(([^()]*)\)', doc):
    flag, said = m.group(1), m.group(2).split(';')[0].strip()
    said = said[len('default '):] if said.startswith('default ') else said
    if flag in defaults and ' ' not in said and not said.startswith('0..') and said != defaults[flag]:
        print(f"docs/bake.md: {flag} ({said}), --help [{defaults[flag]}]", file=sys.stderr); bad = 1
sys.exit(bad)
EOF
    fail "maskbake.h or docs/bake.md states another default than --help"

base=(--low low.obj --high high.ply --size 64)
"$MASKBAKE" bake "${base[@]}" --out none 2>none.err >/dev/null || fail "the bake with no defaults given failed"
"$MASKBAKE" bake "${base[@]}" "${explicit[@]}" --out given 2>given.err >/dev/null ||
    fail "the bake with every default given failed: $(cat given.err)"
cmp -s none.err given.err || fail "stderr differs with the defaults given: $(diff none.err given.err)"

# same_bake A B : the same files, the same bytes, the same report.json but for timings.
same_bake() {
    local a=$1 b=$2 f
    for f in $( (ls "$a"; ls "$b") | sort -u); do
        case "$f" in report.json | stamp.json) continue ;; esac
        [ -f "$a/$f" ] && [ -f "$b/$f" ] || { fail "$f is written by only one of $a and $b"; continue; }
        cmp -s "$a/$f" "$b/$f" || fail "$f differs between $a and $b"
    done
    python3 - "$a/report.json" "$b/report.json" <<'EOF' || fail "report.json differs between $a and $b"
import json, sys
def strip(r):
    for k in ('seconds', 'peak_rss_bytes', 'version'):
        r.pop(k, None)
    for p in r.get('passes', []):
        p.pop('seconds', None)
    r['outputs'] = [o.split('/')[-1] for o in r.get('outputs', [])]
    return r
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
if a != b:
    for k in sorted(set(a) | set(b)):
        if a.get(k) != b.get(k):
            print(f"  {k}: {a.get(k)!r} against {b.get(k)!r}", file=sys.stderr)
    sys.exit(1)
EOF
}
same_bake none given

# The resolved options in report.json hold what --help says.
python3 - bake-defaults.tsv none/report.json "$(nproc)" <<'EOF' || fail "report.json's resolved options differ from --help"
import json, sys
defaults = dict(l.rstrip('\n').split('\t') for l in open(sys.argv[1]))
r = json.load(open(sys.argv[2]))
o = r['options']
ch = o['channels']
got = {
    '--samples': o['samples'], '--sampler': o['sampler'], '--supersample': o['supersample'],
    '--padding': o['padding'], '--tile-size': o['tile_size'], '--backface': o['backface'],
    '--projection': o['projection'], '--bvh': o['bvh'], '--uv-wrap': o['uv_wrap'],
    '--normal-convention': o['normal_convention'], '--max-miss': o['max_miss'],
    '--seed': r['seed'], '--metallic': ch['metallic'], '--ao': ch['ao'],
    '--detail-mask': ch['detail_mask'], '--smoothness': ch['smoothness'],
    '--detail-albedo': ch['albedo_desaturated'], '--detail-smoothness': ch['detail_smoothness'],
    '--detail-normal': 'normal' if (ch['normal_x'], ch['normal_y']) == ('normal.x', 'normal.y') else ch,
    '--outputs': ','.join(x['file'].split('.')[0] for x in o['outputs']) + ',gltf',
}
bad = 0
for flag, value in got.items():
    want = defaults.get(flag)
    if want is None:
        print(f"{flag}: no [default] in --help", file=sys.stderr); bad = 1; continue
    try:
        same = float(want) == float(value)
    except (TypeError, ValueError):
        same = str(value) == want
    if not same:
        print(f"{flag}: --help says [{want}], the bake resolved {value!r}", file=sys.stderr); bad = 1
# The descriptive ones.
if r['threads'] != int(sys.argv[3]):
    print(f"--threads: [all cores] but the bake ran {r['threads']}", file=sys.stderr); bad = 1
if 'adaptive' in r:
    print("--ao-error: [off] but report.json has an adaptive section", file=sys.stderr); bad = 1
if r['inputs'].get('cage') is not None:
    print("--cage: [none] but report.json names a cage", file=sys.stderr); bad = 1
if 'groups' in r:
    print("--groups: [off] but report.json lists groups", file=sys.stderr); bad = 1
sys.exit(bad)
EOF
[ ! -e none/part-1-of-1.json ] && [ -f none/mask.png ] || fail "--shard [off]: the bake did not write the outputs"

# Distances: 10% of the high poly's and 5% of the low poly's bounding-box diagonal.
"$MASKBAKE" info high.ply --json >high-info.json
"$MASKBAKE" info low.obj --json >low-info.json
python3 - none/report.json high-info.json low-info.json <<'EOF' || fail "the default distances differ from --help"
import json, sys
o = json.load(open(sys.argv[1]))['options']
def diagonal(p):
    i = json.load(open(p))
    return sum((hi - lo) ** 2 for lo, hi in zip(i['bbox_min'], i['bbox_max'])) ** 0.5
hd, ld = diagonal(sys.argv[2]), diagonal(sys.argv[3])
bad = 0
for key, want in (('ao_distance', 0.10 * hd), ('ray_front', 0.05 * ld), ('ray_back', 0.05 * ld)):
    if abs(o[key] - want) > 1e-6 * want:
        print(f"{key}: resolved {o[key]}, --help says {want}", file=sys.stderr); bad = 1
sys.exit(bad)
EOF

# The size: the plan resolves a zeroed size as --help says, and --size DEFAULT plans the same.
size=$(awk -F'\t' '$1 == "--size" {print $2}' bake-defaults.tsv)
"$MASKBAKE" plan --low low.obj --json >plan-none.json
"$MASKBAKE" plan --low low.obj --size "$size" --json >plan-given.json
cmp -s plan-none.json plan-given.json || fail "plan --json differs with --size $size given"
python3 -c "
import json, sys
p = json.load(open('plan-none.json'))
sys.exit(0 if (p['width'], p['height']) == ($size, $size) else 1)" || fail "--size: plan resolves $(head -c 200 plan-none.json)"
"$MASKBAKE" plan --low low.obj --json "${plan_explicit[@]}" --size "$size" >plan-explicit.json 2>&1 ||
    fail "plan with every default given failed: $(head -3 plan-explicit.json)"
cmp -s plan-none.json plan-explicit.json || fail "plan --json differs with every default given"

# Adaptive sampling: --samples-min and --samples-max as --help says.
smin=$(awk -F'\t' '$1 == "--samples-min" {print $2}' bake-defaults.tsv)
smax=$(awk -F'\t' '$1 == "--samples-max" {print $2}' bake-defaults.tsv)
"$MASKBAKE" bake "${base[@]}" --ao-error 0.1 --out adaptive-none --quiet || fail "adaptive bake failed"
"$MASKBAKE" bake "${base[@]}" --ao-error 0.1 --samples-min "$smin" --samples-max "$smax" --out adaptive-given --quiet ||
    fail "adaptive bake with the defaults given failed"
same_bake adaptive-none adaptive-given
python3 - adaptive-none/report.json "$smin" "$smax" <<'EOF' || fail "the adaptive defaults differ from --help"
import json, sys
a = json.load(open(sys.argv[1]))['adaptive']
sys.exit(0 if (a['samples_min'], a['samples_max']) == (int(sys.argv[2]), int(sys.argv[3])) else 1)
EOF

# --base-smoothness: 0.5 without a high-poly material ...
"$MASKBAKE" bake "${base[@]}" --smoothness normal-variance --out nv-none --quiet
"$MASKBAKE" bake "${base[@]}" --smoothness normal-variance --base-smoothness 0.5 --out nv-given --quiet
cmp -s nv-none/mask.png nv-given/mask.png || fail "--base-smoothness: not 0.5 without a high-poly material"
# ... and 1 - the material's roughness with one (the two-materials high poly is flat: no spread).
m=(--low materials/low.glb --high materials/high.glb --size 64 --samples 16 --outputs mask)
"$MASKBAKE" bake "${m[@]}" --smoothness normal-variance --out nv-mat --quiet
"$MASKBAKE" bake "${m[@]}" --smoothness "invert(material.roughness)" --out inv-mat --quiet
"$MASKBAKE" compare nv-mat/mask.png inv-mat/mask.png --max-abs 0.0040 >/dev/null ||
    fail "--base-smoothness: not 1 - the high poly's roughness: $("$MASKBAKE" compare nv-mat/mask.png inv-mat/mask.png | tail -1)"
# --material [all]: every material's triangles are baked.
"$MASKBAKE" bake "${m[@]}" --out all-mat --quiet
covered() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['covered_texels'])" "$1/report.json"; }
c_all=$(covered all-mat)
c_sum=0
for k in 0 1; do
    "$MASKBAKE" bake "${m[@]}" --material $k --out mat-$k --quiet
    c_sum=$((c_sum + $(covered mat-$k)))
done
[ "$c_all" -eq "$c_sum" ] || fail "--material [all]: $c_all texels covered, the materials one by one $c_sum"
# --low and --out are required.
set +e
"$MASKBAKE" bake --high high.ply --out x 2>/dev/null; rc_low=$?
"$MASKBAKE" bake --low low.obj --high high.ply 2>/dev/null; rc_out=$?
set -e
[ "$rc_low" -eq 2 ] && [ "$rc_out" -eq 2 ] || fail "[required]: without --low exit $rc_low, without --out $rc_out (want 2)"

# preview and report: "[N]" for --tile, "[DIR/...]" for --out.
for cmd in preview report; do
    "$MASKBAKE" $cmd --help >$cmd-help.txt
    tile=$(grep -E '^  --tile N' $cmd-help.txt | sed -E 's/.*\[([0-9]+)\] *$/\1/')
    file=$(grep -E '^  --out FILE' $cmd-help.txt | sed -E 's/.*\[DIR\/([^]]+)\] *$/\1/')
    [ -n "$tile" ] && [ -n "$file" ] || fail "$cmd --help: no [default] for --tile or --out"
    # The sheet and the page name their folder, so both runs use the same one.
    cp -r none $cmd-dir
    "$MASKBAKE" $cmd $cmd-dir >/dev/null || fail "$cmd with no flags failed"
    [ -f "$cmd-dir/$file" ] || fail "$cmd: no $file in DIR by default"
    mv "$cmd-dir/$file" "$cmd-default-$file"
    "$MASKBAKE" $cmd $cmd-dir --tile "$tile" --out "$cmd-dir/$file" >/dev/null || fail "$cmd with its defaults failed"
    cmp -s "$cmd-default-$file" "$cmd-dir/$file" || fail "$cmd: --tile $tile differs from the default"
done

# pack: "(default X)".
"$MASKBAKE" pack --help >pack-help.txt
grep -q 'layouts (--layout, default hdrp-mask)' pack-help.txt || fail "pack --help: the default layout moved"
pc=$(grep -A2 -- '--png-compression N' pack-help.txt | grep -o '(default [0-9]*)' | grep -o '[0-9]*')
ds=$(grep -A1 -- '--dither-seed N' pack-help.txt | grep -o '(default [0-9]*)' | grep -o '[0-9]*')
fmt=$(grep -- '--format F' pack-help.txt | grep -o '(default [a-z0-9]* for .png' | awk '{print $2}')
[ -n "$pc" ] && [ -n "$ds" ] && [ "$fmt" = u8 ] || fail "pack --help: defaults not found ($pc, $ds, $fmt)"
"$MASKBAKE" pack --r 0.3 --g none/mask.png:g --b 0.7 -o pack-none.png
"$MASKBAKE" pack --r 0.3 --g none/mask.png:g --b 0.7 --layout hdrp-mask --png-compression "$pc" \
    --dither-seed "$ds" --format "$fmt" -o pack-given.png
cmp -s pack-none.png pack-given.png || fail "pack: the defaults given write other bytes"

# info: "--uv-set N ... default 0".
uv=$("$MASKBAKE" info --help | grep -- '--uv-set N' | grep -o 'default [0-9]*' | awk '{print $2}')
"$MASKBAKE" info materials/low.glb --json >info-none.json
"$MASKBAKE" info materials/low.glb --json --uv-set "$uv" >info-given.json
cmp -s info-none.json info-given.json || fail "info: --uv-set $uv differs from the default"

mb_finish
echo "checked $n [default]s of maskbake bake --help"
