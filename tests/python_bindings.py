"""python_bindings.py INCLUDE WELL PLANE CLI - run by tests/python_bindings.sh in a venv with the
installed maskbake module (see there)."""
import ctypes
import os
import subprocess
import sys
import tempfile

import numpy as np

import maskbake
from maskbake import _capi

include, well, plane, cli = sys.argv[1:5]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what, file=sys.stderr)


# 1. The ctypes mirror against the installed header: every field's offset, every struct's size.
lines = ['#include <maskbake.h>', '#include <maskbake/job.h>', '#include <maskbake/report.h>', '#include <stddef.h>', '#include <stdio.h>', 'int main(void) {']
for s in _capi.STRUCTS:
    lines.append('printf("%s %%zu\\n", sizeof(%s));' % (s.__name__, s.__name__))
    for name, _ in s._fields_:
        lines.append('printf("%s.%s %%zu\\n", offsetof(%s, %s));' % (s.__name__, name, s.__name__, name))
lines.append("return 0; }")
with tempfile.TemporaryDirectory() as d:
    src, exe = os.path.join(d, "layout.c"), os.path.join(d, "layout")
    open(src, "w").write("\n".join(lines))
    subprocess.run(["cc", "-std=c11", "-I", include, src, "-o", exe], check=True)
    c_layout = dict(l.rsplit(" ", 1) for l in subprocess.run([exe], capture_output=True, text=True,
                                                              check=True).stdout.splitlines())
for s in _capi.STRUCTS:
    check(int(c_layout[s.__name__]) == ctypes.sizeof(s),
          "sizeof(%s): C %s, ctypes %d" % (s.__name__, c_layout[s.__name__], ctypes.sizeof(s)))
    for name, _ in s._fields_:
        key = "%s.%s" % (s.__name__, name)
        check(int(c_layout[key]) == getattr(s, name).offset,
              "offsetof(%s): C %s, ctypes %d" % (key, c_layout[key], getattr(s, name).offset))
check(maskbake.signal_names()[0] == "ao" and "normal.x" in maskbake.signal_names(), "signal names")

# 2. An open plane: AO exactly 1 on every covered texel, nothing missed.
r = maskbake.bake(os.path.join(plane, "low.obj"), os.path.join(plane, "high.ply"), size=16, samples=16)
ao = r.planes["ao"]
check(ao.shape == (16, 16) and ao.dtype == np.float32, "plane AO shape %s %s" % (ao.shape, ao.dtype))
check(r.coverage.sum() > 200 and np.all(ao[r.coverage == 1] == 1.0), "AO of the open plane is not 1 everywhere")
check(r.stats["miss_texels"] == 0 and r.stats["covered_texels"] == int(r.coverage.sum()), "plane stats %s" % r.stats)

# 3. The well, as the CLI baked it (--size 32 --samples 32 --seed 3 --channels-exr): the same
#    bits, from paths and from NumPy meshes, and the same files.
low, high = os.path.join(well, "low.obj"), os.path.join(well, "high.ply")
cli_ao = maskbake.read_image(os.path.join(cli, "ao.exr"))[:, :, 0]
out = os.path.abspath("py-out")
r = maskbake.bake(low, high, size=32, samples=32, seed=3, out=out, outputs=("mask", "exr"), metallic=0)
check(np.array_equal(r.planes["ao"], cli_ao), "the well's AO differs from the CLI's ao.exr (max %g)"
      % float(np.abs(r.planes["ao"] - cli_ao).max()))
check(0.3 < float(r.planes["ao"][16, 16]) < 0.95, "AO at the well's centre %g (occluded, not open)" % r.planes["ao"][16, 16])
check(sorted(os.path.basename(f) for f in r.files) == ["ao.exr", "mask.png"], "files %s" % r.files)
check(np.array_equal(maskbake.read_image(os.path.join(out, "ao.exr"))[:, :, 0], cli_ao), "ao.exr differs from the CLI's")
cli_mask, py_mask = (maskbake.read_image(os.path.join(d, "mask.png")) for d in (cli, out))
check(np.abs(cli_mask[:, :, 1] - py_mask[:, :, 1]).max() <= 1.0 / 255 + 1e-6, "mask.png's AO differs from the CLI's")
check(np.all(py_mask[:, :, 0] == 0), "metallic=0 is not in mask.png's R")
meshes = maskbake.bake(maskbake.load_mesh(low), maskbake.load_mesh(high), size=32, samples=32, seed=3)
check(np.array_equal(meshes.planes["ao"], cli_ao), "baking NumPy meshes differs from baking the files")
m = maskbake.load_mesh(low)
check(m.positions.shape[1] == 3 and m.uvs.shape == (len(m.indices), 3, 2), "load_mesh arrays")

# 4. Errors: the library's one line, and the output guard.
try:
    maskbake.bake("no-such-low.obj", high)
    check(False, "a missing low poly did not raise")
except maskbake.MaskbakeError as e:
    check(e.code == 3 and "no-such-low.obj" in str(e), "missing file error: %d %s" % (e.code, e))
try:
    maskbake.bake(low, high, smaples=4)
    check(False, "an unknown option did not raise")
except TypeError as e:
    check("samples" in str(e), "unknown option message: %s" % e)
try:
    maskbake.bake(low, high, size=8, out=out)
    check(False, "an existing mask.png was replaced without force")
except FileExistsError:
    pass
check(maskbake.bake(low, high, size=8, out=out, force=True).files, "force=True wrote nothing")

# 5. A high poly loaded from a path reads its normal map (its textures' UV sets are loaded): a
#    plane whose normalTexture holds a constant tilt, baked onto itself, bakes that tilt.
import base64, json, struct
tilt = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
maskbake.write_image("tilt.png", np.tile((tilt * 0.5 + 0.5).astype(np.float32), (4, 4, 1)), format="u16")
pos, uv = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0), struct.pack("<8f", 0, 1, 1, 1, 1, 0, 0, 0)
idx = struct.pack("<6H", 0, 1, 2, 0, 2, 3) + bytes(4)
data = base64.b64encode(pos + uv + idx).decode()
json.dump({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2,
                                       "material": 0}]}],
           "materials": [{"name": "tilted", "normalTexture": {"index": 0}}],
           "textures": [{"source": 0}], "images": [{"uri": "tilt.png"}],
           "buffers": [{"byteLength": 96, "uri": "data:application/octet-stream;base64," + data}],
           "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                           {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1, 1, 0]},
                         {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                         {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}]},
          open("tilted.gltf", "w"))
r = maskbake.bake("tilted.gltf", "tilted.gltf", size=8, signals=("normal.x", "normal.y", "normal.z"), padding="none")
got = np.stack([r.planes["normal." + c][r.coverage == 1] for c in "xyz"], axis=-1) * 2 - 1
check(r.coverage.sum() == 64 and np.abs(got - tilt).max() < 1e-3, "the normal map's tilt: %s" % got[:1])

print("python bindings: %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
