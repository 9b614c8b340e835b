# blender_bake_ao.py - the Blender half of bench/blender_side_by_side.sh, run by Blender's own
# Python (`blender -b --factory-startup -P bench/blender_bake_ao.py -- MODE ...`).
#
# MODE bake: imports LOW (OBJ with UVs) and HIGH (OBJ or PLY) without axis conversion, then
#   bakes Cycles AO (CPU, selected-to-active, the given cage extrusion and AO distance, margin 0)
#   into a float image once per configuration, and writes for each one OUT/<name>.f32 (float32,
#   W x H, rows TOP first like maskbake's images; -1 where Blender baked nothing) and one
#   OUT/blender.json with the seconds of start-up + import, each bake call, and the process's
#   peak RSS. The result is read from image.pixels (rows bottom-up, flipped here), not through
#   image.save(), which writes a float bake sRGB-encoded.
#   Configurations: "off:N" traces N samples with adaptive sampling off, "default:N" keeps
#   Cycles' default (adaptive on, N is then a cap), "ref:N" is the converged reference
#   (adaptive off, another seed).
# MODE compare: reads those files and maskbake's ao.exr/coverage.exr/miss.exr of every run
#   (Blender reads EXR too, so no other image library is needed) and writes the Markdown tables
#   to REPORT.
# MODE ceiling: for bench/adaptive_ceiling.sh, reads OUT/ceiling.json's maskbake runs (uniform
#   counts under several seeds, adaptive targets, a converged reference) and writes REPORT: the
#   rays adaptive sampling needs for each uniform count's RMSE, and those an oracle needs that
#   knows each texel's error scale.
import json
import os
import resource
import sys
import time

T_START = time.perf_counter()

import bpy  # noqa: E402
import numpy as np  # noqa: E402


def args_after_dashes():
    argv = sys.argv
    return argv[argv.index("--") + 1:] if "--" in argv else []


def parse(argv):
    opts = {}
    i = 1
    while i < len(argv):
        key = argv[i]
        if not key.startswith("--") or i + 1 >= len(argv):
            sys.exit("blender_bake_ao.py: bad argument %r" % key)
        opts[key[2:]] = argv[i + 1]
        i += 2
    return opts


def import_mesh(path):
    before = set(bpy.data.objects)
    if path.lower().endswith(".obj"):
        # Identity axes: both meshes keep the file's own frame, as maskbake reads them.
        bpy.ops.wm.obj_import(filepath=path, forward_axis="Y", up_axis="Z")
    elif path.lower().endswith(".ply"):
        bpy.ops.import_mesh.ply(filepath=path)
    else:
        sys.exit("blender_bake_ao.py: %s: only OBJ and PLY are supported" % path)
    new = [o for o in bpy.data.objects if o not in before]
    if len(new) != 1:
        sys.exit("blender_bake_ao.py: %s: expected one object, got %d" % (path, len(new)))
    return new[0]


def obj_has_normals(path):
    with open(path, "rb") as f:
        return any(line.startswith(b"vn ") for line in f)


def bake(opts):
    size = int(opts["size"])
    out = opts["out"]
    os.makedirs(out, exist_ok=True)
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)
    t0 = time.perf_counter()
    low = import_mesh(opts["low"])
    high = import_mesh(opts["high"])
    # An OBJ without normals: maskbake interpolates its welded vertex normals, while Blender's
    # importer shades it flat. On the low poly that moves the cage and the rays' directions, on
    # the high poly it turns the AO hemispheres. Shade both smooth, as maskbake reads them.
    for mesh, path in ((low, opts["low"]), (high, opts["high"])):
        if path.lower().endswith(".obj") and not obj_has_normals(path):
            for p in mesh.data.polygons:
                p.use_smooth = True
    seconds_import = time.perf_counter() - t0

    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    # Debian's Blender is built without OpenImageDenoiser; with denoising on (the default) its AO
    # bake comes out black. maskbake does not denoise either.
    scene.cycles.use_denoising = False
    scene.render.threads_mode = "FIXED"
    scene.render.threads = int(opts["threads"])
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    scene.world.light_settings.distance = float(opts["ao-distance"])
    bk = scene.render.bake
    bk.use_selected_to_active = True
    bk.cage_extrusion = float(opts["cage-extrusion"])
    # Rays start at the extruded surface and go inward: 2 x extrusion reaches as far below the
    # low poly as above it, the window maskbake gets from --ray-front E --ray-back E.
    bk.max_ray_distance = 2 * float(opts["cage-extrusion"])
    bk.margin = 0
    bk.use_clear = False

    image = bpy.data.images.new("ao", size, size, alpha=False, float_buffer=True)
    image.colorspace_settings.name = "Non-Color"
    mat = bpy.data.materials.new("bake")
    mat.use_nodes = True
    node = mat.node_tree.nodes.new("ShaderNodeTexImage")
    node.image = image
    mat.node_tree.nodes.active = node
    low.data.materials.clear()
    low.data.materials.append(mat)

    bpy.ops.object.select_all(action="DESELECT")
    high.select_set(True)
    low.select_set(True)
    bpy.context.view_layer.objects.active = low

    report = {"seconds_start_and_import": time.perf_counter() - T_START, "seconds_import": seconds_import,
              "low_triangles": sum(len(p.vertices) - 2 for p in low.data.polygons),
              "high_triangles": sum(len(p.vertices) - 2 for p in high.data.polygons), "bakes": []}
    fill = np.full(size * size * 4, -1.0, dtype=np.float32)
    fill[3::4] = 1.0
    pixels = np.empty(size * size * 4, dtype=np.float32)
    for config in opts["configs"].split(","):
        mode, samples = config.split(":")
        scene.cycles.samples = int(samples)
        scene.cycles.use_adaptive_sampling = mode == "default"
        scene.cycles.seed = 1 if mode == "ref" else 0
        image.pixels.foreach_set(fill)
        t0 = time.perf_counter()
        bpy.ops.object.bake(type="AO")
        seconds = time.perf_counter() - t0
        image.pixels.foreach_get(pixels)
        ao = pixels[0::4].reshape(size, size)[::-1]  # bottom-up rows -> top first
        name = "%s_%s" % (mode, samples)
        np.ascontiguousarray(ao).tofile(os.path.join(out, name + ".f32"))
        report["bakes"].append({"name": name, "mode": mode, "samples": int(samples), "seconds_bake": seconds})
        print("blender_bake_ao.py: %s: %.2f s" % (name, seconds), flush=True)
    report["peak_rss_bytes"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    with open(os.path.join(out, "blender.json"), "w") as f:
        json.dump(report, f, indent=1)


def read_exr(path, size):
    img = bpy.data.images.load(path)
    img.colorspace_settings.name = "Non-Color"
    if tuple(img.size) != (size, size):
        sys.exit("blender_bake_ao.py: %s: %s, expected %d x %d" % (path, tuple(img.size), size, size))
    px = np.empty(size * size * img.channels, dtype=np.float32)
    img.pixels.foreach_get(px)
    plane = px[0::img.channels].reshape(size, size)[::-1]
    bpy.data.images.remove(img)
    return plane


def interior(valid):
    """Valid texels whose 8 neighbours are valid too (borders and slivers left out)."""
    v = valid.copy()
    v[0, :] = v[-1, :] = v[:, 0] = v[:, -1] = False
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            v[1:-1, 1:-1] &= valid[1 + dy:valid.shape[0] - 1 + dy, 1 + dx:valid.shape[1] - 1 + dx]
    return v


def rmse(a, b, mask):
    d = (a - b)[mask]
    return float(np.sqrt(np.mean(d * d))) if d.size else float("nan")


def compare(opts):
    lines = []

    def print(text=""):  # noqa: A001 - the tables go to the report file, not Blender's stdout
        lines.append(text)

    out = opts["out"]
    size = int(opts["size"])
    with open(os.path.join(out, "blender", "blender.json")) as f:
        bl = json.load(f)
    with open(os.path.join(out, "maskbake.json")) as f:
        mk = json.load(f)
    bl_maps = {b["name"]: np.fromfile(os.path.join(out, "blender", b["name"] + ".f32"), dtype=np.float32).reshape(size, size)
               for b in bl["bakes"]}
    mk_maps, mk_valid = {}, None
    for run in mk["runs"]:
        d = os.path.join(out, run["name"])
        mk_maps[run["name"]] = read_exr(os.path.join(d, "ao.exr"), size)
        if run["ref"]:  # the converged run writes the masks (the same texels in every run)
            mk_valid = (read_exr(os.path.join(d, "coverage.exr"), size) > 0.5) & (read_exr(os.path.join(d, "miss.exr"), size) < 0.5)
    bl_ref_name = [b["name"] for b in bl["bakes"] if b["mode"] == "ref"][0]
    mk_ref_name = [r["name"] for r in mk["runs"] if r["ref"]][0]
    bl_valid = bl_maps[bl_ref_name] >= 0
    both = interior(bl_valid & mk_valid)
    print("## Blender 3.4 Cycles and maskbake side by side\n")
    print("%d x %d, %d high-poly triangles onto %d low-poly triangles, AO distance %s, cage extrusion %s, %s threads. "
          "Errors over the %d interior texels both tools cover (8 neighbours covered too), each tool against its "
          "own converged bake (Blender: adaptive off, %d samples; maskbake: %d samples, another seed).\n"
          % (size, size, bl["high_triangles"], bl["low_triangles"], opts["ao-distance"], opts["cage-extrusion"],
             opts["threads"], int(both.sum()), int(bl_ref_name.split("_")[1]), mk["ref_samples"]))
    print("| tool | mode | samples | whole process s | bake call s | peak RSS MB | RMSE vs own converged |")
    print("|---|---|---:|---:|---:|---:|---:|")
    start = bl["seconds_start_and_import"]
    for b in bl["bakes"]:
        if b["mode"] == "ref":
            continue
        print("| Blender | adaptive %s | %d | %.1f | %.1f | %.0f | %.5f |"
              % ("off" if b["mode"] == "off" else "on (default)", b["samples"], start + b["seconds_bake"],
                 b["seconds_bake"], bl["peak_rss_bytes"] / 2**20, rmse(bl_maps[b["name"]], bl_maps[bl_ref_name], both)))
    for run in mk["runs"]:
        if run["ref"]:
            continue
        print("| maskbake | %s%s | %d | %.1f | %.1f | %.0f | %.5f |"
              % (run["sampler"], " --ao-error %s" % run["ao_error"] if run.get("ao_error") else "", run["samples"],
                 run["seconds_process"], run["seconds_bake"], run["peak_rss_bytes"] / 2**20,
                 rmse(mk_maps[run["name"]], mk_maps[mk_ref_name], both)))
    print("\nBlender's whole-process figure is its start-up and import (%.1f s, %.1f s of it importing) plus the "
          "bake call: one Blender process baked every row, so its peak RSS is the largest of them. Blender's "
          "converged bake took %.1f s, maskbake's %.1f s.\n"
          % (start, bl["seconds_import"], [b["seconds_bake"] for b in bl["bakes"] if b["mode"] == "ref"][0],
             [r["seconds_bake"] for r in mk["runs"] if r["ref"]][0]))
    diff = (bl_maps[bl_ref_name] - mk_maps[mk_ref_name])[both]
    big = np.abs(diff) > 0.1
    print("Between the converged results (interior texels): RMSE %.5f, mean difference (Blender - maskbake) %+.5f, "
          "%.2f%% of texels differ by more than 0.1 (largest %.3f); without those, RMSE %.5f. maskbake covers %d "
          "texels Blender leaves empty, Blender %d maskbake leaves empty."
          % (float(np.sqrt(np.mean(diff * diff))), float(diff.mean()), 100.0 * big.mean(), float(np.abs(diff).max()),
             float(np.sqrt(np.mean(diff[~big] ** 2))) if (~big).any() else float("nan"),
             int((mk_valid & ~bl_valid).sum()), int((bl_valid & ~mk_valid).sum())))
    with open(opts["report"], "w") as f:
        f.write("\n".join(lines) + "\n")


def rays_at(points, target):
    """Rays per texel at which the (rays, rmse) curve reaches target, log-log between the two
    points that bracket it; nan when none do."""
    points = sorted(points)
    for (r0, e0), (r1, e1) in zip(points, points[1:]):
        if e0 >= target >= e1 and e0 > e1:
            return float(np.exp(np.log(r0) + (np.log(target) - np.log(e0)) * (np.log(r1) - np.log(r0)) / (np.log(e1) - np.log(e0))))
    return float("nan")


def ceiling(opts):
    out = opts["out"]
    size = int(opts["size"])
    with open(os.path.join(out, "ceiling.json")) as f:
        runs = json.load(f)
    ref_dir = os.path.join(out, runs["ref"])
    ref = read_exr(os.path.join(ref_dir, "ao.exr"), size)
    mask = (read_exr(os.path.join(ref_dir, "coverage.exr"), size) > 0.5) & (read_exr(os.path.join(ref_dir, "miss.exr"), size) < 0.5)
    counts = sorted(runs["counts"])
    seeds = runs["seeds"]
    # err2[s][k]: each covered texel's squared error, seed s, count k
    err2 = np.stack([np.stack([((read_exr(os.path.join(out, "u%d_s%d" % (n, sd), "ao.exr"), size) - ref)[mask]).astype(np.float64) ** 2
                               for n in counts]) for sd in seeds])
    held = err2[-1]
    uniform = [(float(n), float(np.sqrt(held[k].mean()))) for k, n in enumerate(counts)]
    adaptive = []
    for t in runs["targets"]:
        d = os.path.join(out, "a%s" % t)
        with open(os.path.join(d, "report.json")) as f:
            rep = json.load(f)
        adaptive.append((rep["rays"]["ao"] / rep["projection_hits"], rmse(read_exr(os.path.join(d, "ao.exr"), size), ref, mask)))
    # The oracle: every texel's MSE as c * n^-alpha, alpha the uniform runs' own slope and c from
    # every count of the other seeds, each texel given the count minimising MSE + lambda * n;
    # scored on the held-out seed, so luck in the runs it learnt from does not count.
    n_arr = np.array(counts, dtype=np.float64)
    alpha = -np.polyfit(np.log(n_arr), np.log(err2.mean(axis=(0, 2))), 1)[0]
    scale = n_arr ** -alpha
    c = (err2[:-1] / scale[None, :, None]).mean(axis=(0, 1))
    curve = []
    for lam in np.geomspace(1e-14, 1e-2, 800):
        k = np.argmin(c[:, None] * scale[None, :] + lam * n_arr[None, :], axis=1)
        curve.append((float(n_arr[k].mean()), float(np.sqrt(held[k, np.arange(held.shape[1])].mean()))))
    lines = ["%d x %d, %d covered texels; RMSE against a %d-sample bake of another seed; uniform errors from seed %d "
             "(the oracle learnt from seeds %s). MSE falls as n^-%.2f.\n"
             % (size, size, int(mask.sum()), runs["ref_samples"], seeds[-1], ", ".join(str(x) for x in seeds[:-1]), alpha),
             "| uniform samples | uniform RMSE | adaptive rays for it | adaptive: fewer rays | oracle rays for it | oracle: fewer rays |",
             "|---:|---:|---:|---:|---:|---:|"]
    for n, e in uniform:
        a = rays_at(adaptive, e)
        o = min([r for r, x in curve if x <= e], default=float("nan"))  # the oracle's fewest rays to e
        lines.append("| %d | %.5f | %.1f | %.2fx | %.1f | %.2fx |" % (n, e, a, n / a, o, n / o))
    lines.append("\nAdaptive runs (target: rays per texel, RMSE): " +
                 "; ".join("%s: %.1f, %.5f" % (t, r, e) for t, (r, e) in zip(runs["targets"], adaptive)))
    with open(opts["report"], "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    argv = args_after_dashes()
    modes = {"bake": bake, "compare": compare, "ceiling": ceiling}
    if not argv or argv[0] not in modes:
        sys.exit("usage: blender -b --factory-startup -P blender_bake_ao.py -- bake|compare|ceiling --key value ...")
    modes[argv[0]](parse(argv))


main()
