#!/usr/bin/env bash
# cli_report.sh - `bake --preview`, `bake --report-html`, `maskbake report DIR` and the batch's
# index.html:
#   - the sheet a bake draws from its in-memory coverage, misses and rays per texel is, tile for
#     tile, the one drawn from the same planes as EXR files; with the EXRs, the bake's own sheet
#     is byte for byte what `maskbake preview` draws afterwards (one piece serves both);
#   - the sheet and page are listed in report.json, which stays the newest file, so a re-bake
#     needs no --force, also after `maskbake preview` / `maskbake report` redrew them;
#   - report.html inlines everything (no URL it would fetch), its figures carry report.json's
#     values, maps above 2048 a side reach its 3D view downsampled; a user's report.html is
#     never replaced without --force;
#   - `maskbake batch` writes index.html linking each job's report.html with its status.
set -euo pipefail
: "${MASKBAKE:?}" "${MB_TEST_TMP:?}" "${MB_SOURCE_DIR:?}"
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch cli_report
cd "$T"
D="$MB_SOURCE_DIR/fixtures/demo"
# Short search distances: some texels miss, so the coverage tile has magenta to compare.
bake=(bake --low "$D/low.obj" --high "$D/high.ply" --size 96 --ao-error 0.1 --samples-max 64 --seed 5
      --ray-front 0.02 --ray-back 0.02 --metallic 0 --quiet)

expect 0 "$MASKBAKE" "${bake[@]}" --out mem --preview
expect 0 "$MASKBAKE" "${bake[@]}" --out exr --preview --channels-exr
[ -f mem/preview.png ] && [ ! -e mem/coverage.exr ] || fail "bake --preview: no sheet, or EXRs it was not asked for"
python3 - mem/report.json <<'PY' || fail "report.json does not list preview.png or has no misses"
import json, sys
r = json.load(open(sys.argv[1]))
assert any(o.endswith("/preview.png") for o in r["outputs"]), r["outputs"]
assert r["miss_texels"] > 0, r["miss_texels"]
assert all("needed_by" in p for p in r["passes"]), r["passes"]
PY
[ "$(find mem exr -name '.maskbake-*' | wc -l)" -eq 0 ] || fail "a staging folder was left behind"

# The bake's sheet from files equals the one maskbake preview draws from the same folder.
expect 0 "$MASKBAKE" preview exr --out exr_again.png --json
cp "$T/out" exr_layout.json
cmp -s exr/preview.png exr_again.png || fail "bake --preview and maskbake preview draw different sheets"

# The coverage and heat tiles from memory are those from the EXRs: same pixels. Without the
# EXRs, ao.exr's box (the flow's second, 256 + 8 px wide) is missing from mem's sheet, so the
# heat maps sit one box further left there.
for label in "coverage, misses, UVs" "ao_rays.exr rays/texel" "ao_error.exr AO error"; do
    read -r exr_rect mem_rect < <(python3 - exr_layout.json "$label" <<'PY'
import json, sys
t = [t for t in json.load(open(sys.argv[1]))["tiles"] if t["label"].startswith(sys.argv[2])][0]
shift = 0 if sys.argv[2].startswith("coverage") else 256 + 8
print("%dx%d+%d+%d %dx%d+%d+%d" % (t["width"], t["height"], t["x"], t["y"],
                                   t["width"], t["height"], t["x"] - shift, t["y"]))
PY
)
    oiiotool mem/preview.png --cut "$mem_rect" -o mem_tile.png
    oiiotool exr/preview.png --cut "$exr_rect" -o exr_tile.png
    idiff -fail 0 -warn 0 mem_tile.png exr_tile.png >/dev/null || fail "the '$label' tile from memory differs from the EXR's"
done

# Re-baking replaces the bake's sheet without --force, also after maskbake preview redrew it.
expect 0 "$MASKBAKE" preview mem
expect 0 "$MASKBAKE" "${bake[@]}" --out mem --preview

# --report-html: the page, listed; every figure as report.json has it; nothing to fetch.
expect 0 "$MASKBAKE" "${bake[@]}" --out page --report-html
[ -f page/report.html ] && [ -f page/preview.png ] || fail "bake --report-html wrote no page or no sheet"
[ page/report.json -nt page/report.html ] || [ ! page/report.html -nt page/report.json ] ||
    fail "report.json is older than the page it lists"
python3 - page "${MB_REPORT_3D:-1}" <<'PY' || fail "report.html does not carry report.json's figures, or references outside files"
import html.parser, json, re, sys
d = sys.argv[1]
view = sys.argv[2] == "1"  # built with the 3D view (web/'s packages)
r = json.load(open(d + "/report.json"))
text = open(d + "/report.html").read()
assert any(o.endswith("/report.html") for o in r["outputs"]), r["outputs"]
class Figures(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(); self.values = {}; self.urls = []
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "data-key" in a: self.values[a["data-key"]] = json.loads(a["data-value"])
        for k in ("src", "href"):
            if k in a and not a[k].startswith(("data:", "#")): self.urls.append(a[k])
p = Figures(); p.feed(text)
def at(path):
    v = r
    for k in path.split("."): v = v[int(k)] if isinstance(v, list) else v[k]
    return v
for k, v in p.values.items(): assert at(k) == v, (k, v, at(k))
for k in ("texels", "covered_texels", "miss_texels", "backface_hits", "outside_in_disagreements",
          "inside_out_triangles", "rays.ao", "seconds.total",
          "passes.0.rays", "options.width", "adaptive.rays_per_texel.max"):
    assert k in p.values, k
assert not p.urls, p.urls
if view:
    for name in ("model.gltf", "model.bin", "orm.png", "normal.png"):
        assert '"%s":{"type"' % name in text, name
else:
    # No viewer: the page says so and carries neither the bundle nor the model's files.
    assert "3D view</h2><p id=\"view-status\" class=\"rem\">not included" in text
    assert 'id="mb-files"' not in text and "mb-canvas" not in text
assert not re.search(r"\bfetch\(\s*['\"]https?:", text)
PY
size=$(stat -c %s page/report.html)
echo "report.html of a 96x96 demo bake: $size bytes"

# Maps above 2048 a side reach the 3D view downsampled to fit 2048 (constant sources: no rays);
# without the view no copy is made.
expect 0 "$MASKBAKE" bake --low "$D/low.obj" --out wide --size 2100x1000 --ao 1 --metallic 0 --smoothness 0.5 \
    --outputs mask,orm,gltf --report-html --quiet
python3 - wide/report.html "${MB_REPORT_3D:-1}" <<'PY' || fail "a 2100-wide orm.png was not embedded at 2048 x 975"
import base64, json, re, struct, sys
text = open(sys.argv[1]).read()
if sys.argv[2] != "1":
    assert 'id="mb-files"' not in text and "not included" in text
    sys.exit(0)
files = json.loads(re.search(r'<script type="application/json" id="mb-files">(.*?)</script>', text, re.S).group(1))
png = base64.b64decode(files["orm.png"]["data"])
assert png[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", png[16:24]) == (2048, 975), png[:24]
PY
[ "$(find wide -name '.maskbake-*' | wc -l)" -eq 0 ] || fail "the downsampled copy's scratch file was left behind"

# maskbake report DIR: the page for an existing folder; run twice (its own page is replaced);
# a page that is not maskbake's is kept without --force.
expect 0 "$MASKBAKE" report exr
grep -q '<meta name="generator" content="maskbake">' exr/report.html || fail "maskbake report wrote no page"
expect 0 "$MASKBAKE" report exr
echo "<html>mine</html>" >exr/mine.html
expect 4 "$MASKBAKE" report exr --out exr/mine.html
grep -q mine exr/mine.html || fail "maskbake report replaced a user's page"
expect 2 "$MASKBAKE" report exr --out exr/report.json
expect 2 "$MASKBAKE" report exr --out exr/orm.png
expect 2 "$MASKBAKE" report exr --out exr/preview.png
expect 3 "$MASKBAKE" report "$T/nothing-here"
expect 0 "$MASKBAKE" "${bake[@]}" --out exr --report-html --channels-exr

# batch: index.html next to batch.json, one row per job, a link to each report that exists.
mkdir -p b
cat >b/manifest.json <<JSON
{"jobs": [{"low": "$D/low.obj", "high": "$D/high.ply", "out": "out/one", "size": 48, "samples": 8,
           "channels": {"metallic": 0}, "report_html": true},
          {"low": "missing.obj", "out": "out/broken", "size": 48, "channels": {"ao": 1}}]}
JSON
expect 1 "$MASKBAKE" batch b/manifest.json
python3 - b <<'PY' || fail "index.html does not list the jobs with their reports"
import html.parser, json, os, sys
d = sys.argv[1]
jobs = json.load(open(d + "/batch.json"))["jobs"]
class Index(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(); self.links = []; self.status = {}; self.key = None
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "a": self.links.append(a["href"])
        self.key = a.get("data-key")
    def handle_data(self, data):
        if self.key: self.status[self.key] = data; self.key = None
p = Index(); p.feed(open(d + "/index.html").read())
assert [p.status["jobs.%d.status" % i] for i in range(len(jobs))] == [j["status"] for j in jobs], p.status
assert all(abs(float(p.status["jobs.%d.seconds" % i]) - j["seconds"]) <= 0.0051 for i, j in enumerate(jobs))
assert len(p.links) == 1 and os.path.isfile(os.path.join(d, p.links[0])), p.links
PY
echo "<p>mine</p>" >b/index.html
expect 4 "$MASKBAKE" batch b/manifest.json
grep -q mine b/index.html || fail "batch replaced an index.html it did not write"
