#!/usr/bin/env bash
# layering.sh - the include rules of the folders (DESIGN: the arrows point one way), read from
# every #include "..." of the sources:
#   - core/ and mesh/ include only the public headers (maskbake.h, maskbake/*.h), core/ and mesh/
#     headers; mesh/ never names a mask map (no hdrp_mask_map, mask_uri: the glTF writer with
#     the baked material is pack/'s);
#   - bake/ includes no pack/, cli/ or report/ header and no OpenImageIO;
#   - pack/ includes no bake/, cli/ or report/ header; report/ no cli/ or bake/ header;
#   - output/ (identity, output sets, the guard) includes no bake/, cli/ or report/ header;
#   - job/ (a whole bake into a folder, maskbake/job.h) includes only the public headers and its
#     own job/ headers: it is built on the library's public API, under cli/;
#   - cli/ includes only the public headers (maskbake.h, maskbake/*.h) and its own cli/ headers:
#     the command is a front end over the library's public API, nothing else.
set -euo pipefail
: "${MB_SOURCE_DIR:?}"
python3 - "$MB_SOURCE_DIR" <<'PY'
import os, re, sys
root = sys.argv[1]
inc = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
problems = []
def sources(folder):
    d = os.path.join(root, folder)
    for name in sorted(os.listdir(d)):
        if name.endswith((".c", ".h", ".cpp")):
            yield folder + "/" + name, open(os.path.join(d, name), encoding="utf-8").read()
public = lambda h: h == "maskbake.h" or h.startswith("maskbake/")
def check(folder, ok, why):
    for rel, text in sources(folder):
        for h in inc.findall(text):
            if not ok(h):
                problems.append("%s includes \"%s\": %s" % (rel, h, why))
check("core", lambda h: public(h) or h.startswith("core/"), "core/ is used by all and uses none")
check("mesh", lambda h: public(h) or h.startswith(("core/", "mesh/")), "mesh/ knows meshes only")
check("bake", lambda h: not h.startswith(("pack/", "cli/", "report/", "job/")) and "OpenImageIO" not in h,
      "bake/ knows meshes, Embree and its passes")
check("pack", lambda h: not h.startswith(("bake/", "cli/", "report/", "job/")), "pack/ knows images, layouts and glTF")
check("output", lambda h: not h.startswith(("bake/", "cli/", "report/", "job/")),
      "output/ knows files, meshes' references and images, not bakes or the CLI")
check("report", lambda h: not h.startswith(("cli/", "bake/", "job/")), "report/ sits under cli/, over pack/")
check("job", lambda h: public(h) or h.startswith("job/"),
      "job/ runs a bake on the public API only (maskbake.h, maskbake/*.h)")
check("cli", lambda h: public(h) or h.startswith("cli/"),
      "cli/ uses the public API only (maskbake.h, maskbake/*.h)")
for rel, text in sources("mesh"):
    for word in ("hdrp_mask_map", "mask_uri", "orm_uri"):
        if word in text:
            problems.append("%s names %s: mesh/ must not know mask maps" % (rel, word))
for p in problems:
    print("FAIL:", p, file=sys.stderr)
print("layering: %d rule breaks" % len(problems))
sys.exit(1 if problems else 0)
PY
