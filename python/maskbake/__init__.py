"""maskbake: bake AO and the other mask-map signals of a high poly onto a low poly's UV atlas.

Python bindings (ctypes) of the installed libmaskbake.so; planes and meshes are NumPy arrays.

    import maskbake
    r = maskbake.bake("low.obj", "high.ply", size=512, samples=64, out="maps", metallic=0)
    r.planes["ao"]      # float32 (height, width), 1 = open
    r.coverage          # uint8 (height, width), 1 where a low-poly triangle covers the texel
    r.files             # the files written into maps/ (mask.png, ...)

Option names and defaults are the C library's (maskbake.h, mb_bake_options): a zero or None
value means the library's default.
"""
import ctypes
import difflib
import os

import numpy as np

from . import _capi as C

__all__ = ["Mesh", "BakeResult", "MaskbakeError", "load_mesh", "bake", "read_image",
           "write_image", "signal_names", "version"]

__version__ = "0.1.0"

_RESULTS = {1: "failed", 2: "usage", 3: "input", 4: "output", 5: "out of memory"}


class MaskbakeError(Exception):
    """A library call failed: .code is the mb_result (2 usage, 3 input, 4 output, ...), the
    message is the library's one line naming the file and the problem."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


def _check(code, err):
    if code != 0:
        raise MaskbakeError(code, err.message.decode("utf-8", "replace") or _RESULTS.get(code, "error"))


def version():
    """The bindings' version, which is the MB_VERSION_STRING of the maskbake.h they mirror."""
    return __version__


def signal_names():
    """Every signal a bake can compute, in mb_signal order ("ao", "normal-variance", ...)."""
    return [C.lib.mb_signal_name(i).decode() for i in range(C.MB_SIG_COUNT)]


class Mesh:
    """A triangle mesh as NumPy arrays: positions (V, 3) float64, indices (T, 3) uint32
    (counter-clockwise = front), uvs (T, 3, 2) float32 per corner in glTF's convention (origin
    top-left) or None, normals (V, 3) float32 or None."""

    def __init__(self, positions, indices, uvs=None, normals=None):
        self.positions = np.ascontiguousarray(positions, dtype=np.float64).reshape(-1, 3)
        self.indices = np.ascontiguousarray(indices, dtype=np.uint32).reshape(-1, 3)
        self.uvs = None if uvs is None else np.ascontiguousarray(uvs, dtype=np.float32).reshape(-1, 3, 2)
        self.normals = None if normals is None else np.ascontiguousarray(normals, dtype=np.float32).reshape(-1, 3)
        if self.uvs is not None and len(self.uvs) != len(self.indices):
            raise ValueError("uvs has %d triangles, indices %d" % (len(self.uvs), len(self.indices)))
        if self.normals is not None and len(self.normals) != len(self.positions):
            raise ValueError("normals has %d vertices, positions %d" % (len(self.normals), len(self.positions)))

    def _c(self):
        """An mb_mesh viewing these arrays (valid while self lives)."""
        m = C.mb_mesh()
        m.vertex_count = len(self.positions)
        m.positions = self.positions.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        m.triangle_count = len(self.indices)
        m.indices = self.indices.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32))
        if self.uvs is not None:
            m.uvs = self.uvs.ctypes.data_as(ctypes.POINTER(ctypes.c_float))
        if self.normals is not None:
            m.normals = self.normals.ctypes.data_as(ctypes.POINTER(ctypes.c_float))
        return m


def _array(ptr, shape, dtype):
    """A copy of the C array ptr of that shape, or None for a NULL pointer."""
    if not ptr:
        return None
    return np.ctypeslib.as_array(ptr, shape=shape).astype(dtype, copy=True)


def _load_c(path, require_uvs=False, skip_uvs=False, uv_set=0, texture_uvs=False):
    opts = C.mb_load_options(require_uvs=int(require_uvs), uv_set=uv_set, skip_uvs=int(skip_uvs),
                             texture_uvs=int(texture_uvs))
    mesh, err = C.mb_mesh(), C.mb_error()
    _check(C.lib.mb_mesh_load(os.fsencode(path), ctypes.byref(opts), ctypes.byref(mesh), ctypes.byref(err)), err)
    return mesh


def load_mesh(path, uv_set=0, require_uvs=False):
    """Loads an OBJ, PLY, OFF, STL, glTF or GLB file (mb_mesh_load) into a Mesh."""
    m = _load_c(path, require_uvs=require_uvs, uv_set=uv_set)
    try:
        v, t = m.vertex_count, m.triangle_count
        return Mesh(_array(m.positions, (v, 3), np.float64), _array(m.indices, (t, 3), np.uint32),
                    uvs=_array(m.uvs, (t, 3, 2), np.float32), normals=_array(m.normals, (v, 3), np.float32))
    finally:
        C.lib.mb_mesh_free(ctypes.byref(m))


class BakeResult:
    """What bake() returns: planes (signal name -> float32 (height, width) array), coverage and
    miss (uint8 arrays), stats (the library's mb_bake_stats as a dict) and files (paths written)."""

    def __init__(self, planes, coverage, miss, stats, files):
        self.planes, self.coverage, self.miss, self.stats, self.files = planes, coverage, miss, stats, files

    def __repr__(self):
        h, w = self.coverage.shape
        return "BakeResult(%dx%d, planes=%s, files=%s)" % (w, h, sorted(self.planes), self.files)


_ENUMS = {
    "sampler": {"sobol": 3, "random": 1, "stratified": 2},
    "backface": {"flip": 0, "ignore": 1, "keep": 2},
    "projection": {"nearest": 0, "cage-first": 1},
    "bvh": {"medium": 0, "low": 1, "high": 2},
    "uv_wrap": {"repeat": 0, "clip": 1},
    "normal_convention": {"opengl": 0, "directx": 1},
    "denoise": {"off": 0, "on": 1},
}
_NUMBERS = ("samples", "ao_distance", "ray_front", "ray_back", "supersample", "seed", "ao_error",
            "samples_min", "samples_max", "threads", "tile_size")
# Layout outputs: the name bake(outputs=...) takes, the built-in layout, the file written.
_LAYOUTS = {"mask": ("hdrp-mask", "mask.png"), "orm": ("gltf-orm", "orm.png"),
            "detail": ("hdrp-detail", "detail.png"), "normal": ("normal", "normal.png")}
_OPTION_NAMES = set(_NUMBERS) | set(_ENUMS) | {"size", "padding", "floor", "base_smoothness", "signals"}


def _options(kw):
    o = C.mb_bake_options()
    for name, value in kw.items():
        if name not in _OPTION_NAMES:
            near = difflib.get_close_matches(name, sorted(_OPTION_NAMES), n=1)
            raise TypeError("bake: unknown option %r%s" % (name, " (did you mean %r?)" % near[0] if near else ""))
        if value is None:
            continue
        if name == "size":
            w, h = (value, value) if isinstance(value, int) else value
            o.width, o.height = int(w), int(h)
        elif name == "padding":
            if isinstance(value, str):
                if value not in ("none", "inf"):
                    raise ValueError("bake: padding %r: a number of texels, 'none' or 'inf'" % value)
                o.padding = -1 if value == "none" else -2
            else:
                o.padding = int(value)
        elif name == "floor":
            o.floor = int(bool(value))
        elif name == "base_smoothness":
            o.has_base_smoothness, o.base_smoothness = 1, float(value)
        elif name in _ENUMS:
            if value not in _ENUMS[name]:
                raise ValueError("bake: %s %r: one of %s" % (name, value, ", ".join(_ENUMS[name])))
            setattr(o, name, _ENUMS[name][value])
        elif name == "signals":
            bits = 0
            for s in value:
                i = C.lib.mb_signal_from_name(s.encode())
                if i >= C.MB_SIG_COUNT:
                    near = difflib.get_close_matches(s, signal_names(), n=1)
                    raise ValueError("bake: unknown signal %r%s" % (s, " (did you mean %r?)" % near[0] if near else ""))
                bits |= 1 << i
            o.signals, o.signals_given = bits, 1
        else:
            setattr(o, name, value)
    return o


def _stats(s):
    d = {name: getattr(s, name) for name, _ in C.mb_bake_stats._fields_ if name != "passes"}
    d["passes"] = [{"name": p.name.decode(), "rays": p.rays, "texels": p.texels, "seconds": p.seconds}
                   for p in s.passes[:s.pass_count]]
    return d


def _guard(path, force):
    if os.path.lexists(path) and not force:
        raise FileExistsError("%s: exists; not replaced (pass force=True)" % path)


def _write_layout(path, layout_name, planes, constants, width, height):
    chan = {C.lib.mb_channel_name(i).decode(): i for i in range(C.MB_CH_COUNT)}
    cset = C.mb_channel_set()
    C.lib.mb_channel_set_init(ctypes.byref(cset), width, height)
    keep = []
    sources = {"ao": "ao", "normal_x": "normal.x", "normal_y": "normal.y", "normal_z": "normal.z",
               "smoothness": "filtered-smoothness"}
    for channel, signal in sources.items():
        if signal in planes:
            a = np.ascontiguousarray(planes[signal], dtype=np.float32)
            keep.append(a)
            cset.planes[chan[channel]] = a.ctypes.data_as(ctypes.POINTER(ctypes.c_float))
    for channel, value in constants.items():
        if value is not None:
            cset.constants[chan[channel]] = float(value)
    err = C.mb_error()
    layout = C.lib.mb_layout_find(layout_name.encode())
    _check(C.lib.mb_layout_write(os.fsencode(path), layout, ctypes.byref(cset), None, ctypes.byref(err)), err)


def bake(low, high=None, out=None, outputs=("mask",), metallic=None, smoothness=None,
         detail_mask=None, force=False, **options):
    """Bakes high onto low's UV atlas (mb_bake) and returns a BakeResult.

    low, high: a Mesh or a mesh file path; high may be None when no signal reads it.
    options: size (int or (width, height)), samples, signals (names, default ("ao",)), seed,
      ao_distance (math.inf: unlimited), ray_front, ray_back, supersample, padding (texels,
      'none', 'inf'), sampler, threads, floor, tile_size, backface, projection, bvh, uv_wrap,
      ao_error, samples_min, samples_max, base_smoothness, normal_convention, denoise ('off',
      'on'); None or absent
      is the library's default.
    out: a folder to write into (made if missing): outputs names the layouts ("mask" ->
      mask.png, "orm" -> orm.png, "detail", "normal") and "exr" writes each baked plane as
      <signal>.exr (32-bit float, as `maskbake bake --channels-exr`). metallic, smoothness,
      detail_mask: the constant of that layout channel (default: the channel's neutral value);
      a baked filtered-smoothness fills smoothness. An existing file is not replaced unless force.
    """
    opts = _options(options)
    owned, refs = [], []
    # A high poly's textures' UV sets are loaded when a signal reads its textures (its material
    # signals, or the shading normal its normal map perturbs), as `maskbake bake` loads it.
    reads_textures = bool(opts.signals_given) and any(
        opts.signals >> i & 1 for i in range(C.MB_SIG_COUNT)
        if C.lib.mb_signal_name(i).decode().startswith(("material.", "normal", "filtered-smoothness")))

    def c_mesh(m, role):
        if m is None:
            return None
        if isinstance(m, Mesh):
            refs.append(m)
            return ctypes.pointer(m._c())
        cm = _load_c(m, require_uvs=(role == "low"), skip_uvs=(role == "high"),
                     texture_uvs=(role == "high" and reads_textures))
        owned.append(cm)
        return ctypes.pointer(cm)

    result, err = C.mb_bake_result(), C.mb_error()
    try:
        lo, hi = c_mesh(low, "low"), c_mesh(high, "high")
        _check(C.lib.mb_bake(lo, hi, ctypes.byref(opts), ctypes.byref(result), ctypes.byref(err)), err)
        w, h = result.width, result.height
        planes = {C.lib.mb_signal_name(i).decode(): _array(result.signals[i], (h, w), np.float32)
                  for i in range(C.MB_SIG_COUNT) if result.signals[i]}
        coverage = _array(result.coverage, (h, w), np.uint8)
        miss = _array(result.miss, (h, w), np.uint8)
        stats = _stats(result.stats)
    finally:
        C.lib.mb_bake_result_free(ctypes.byref(result))
        for cm in owned:
            C.lib.mb_mesh_free(ctypes.byref(cm))
    files = []
    if out is not None:
        unknown = [o for o in outputs if o not in _LAYOUTS and o != "exr"]
        if unknown:
            raise ValueError("bake: unknown output %r (one of %s, exr)" % (unknown[0], ", ".join(_LAYOUTS)))
        targets = [(o, os.path.join(out, _LAYOUTS[o][1])) for o in outputs if o in _LAYOUTS]
        if "exr" in outputs:
            targets += [("exr:" + s, os.path.join(out, s + ".exr")) for s in planes]
        for _, path in targets:
            _guard(path, force)
        os.makedirs(out, exist_ok=True)
        constants = {"metallic": metallic, "smoothness": smoothness, "detail_mask": detail_mask}
        for what, path in targets:
            if what.startswith("exr:"):
                write_image(path, planes[what[4:]], format="float")
            else:
                _write_layout(path, _LAYOUTS[what][0], planes, constants, w, h)
            files.append(path)
    return BakeResult(planes, coverage, miss, stats, files)


_FORMATS = {None: 0, "u8": 1, "u16": 2, "half": 3, "float": 4}


def read_image(path):
    """Reads an image (mb_image_read: linear floats, unassociated alpha) as a float32 array of
    shape (height, width, channels)."""
    im, err = C.mb_image(), C.mb_error()
    _check(C.lib.mb_image_read(os.fsencode(path), ctypes.byref(im), ctypes.byref(err)), err)
    try:
        return _array(im.pixels, (im.height, im.width, im.channels), np.float32)
    finally:
        C.lib.mb_image_free(ctypes.byref(im))


def write_image(path, pixels, format=None):
    """Writes a (height, width) or (height, width, channels) array (mb_image_write): format by
    extension, linear; format None (the extension's default), 'u8', 'u16', 'half' or 'float'."""
    a = np.ascontiguousarray(pixels, dtype=np.float32)
    if a.ndim == 2:
        a = a[:, :, None]
    im = C.mb_image(a.shape[1], a.shape[0], a.shape[2], a.ctypes.data_as(ctypes.POINTER(ctypes.c_float)))
    wo = C.mb_image_write_options(format=_FORMATS[format], no_dither=1)
    err = C.mb_error()
    _check(C.lib.mb_image_write(os.fsencode(path), ctypes.byref(im), ctypes.byref(wo), ctypes.byref(err)), err)
