#!/usr/bin/env python3
"""real_asset_standins.py - generated stand-ins with the structure of layered production models.

    python3 tests/real_asset_standins.py OUT

writes OUT/NAME_high.obj and OUT/NAME_low.obj for each stand-in, all deterministic (fixed
tessellations, coordinates printed to 6 decimals):

- sculpt: a head shell (sphere of radius 1) with two eye sockets 0.1 deep holding separate eye
  spheres, and a mouth slit through the shell behind which a teeth row (separate boxes) runs
  wider than the slit, so the lips (the shell over an inner lip surface 0.018 under it) enclose
  its ends; low poly: a UV sphere of radius 0.99, between the lips' two surfaces as a
  decimation or a retopology averages them.
- hardsurface: a box hull with detail panels (thin closed slabs) floating 0.02 off its faces,
  the classic floating-geometry case; low poly: the box (8 shared corners) with a six-square
  atlas.
- helmet: an outer shell (radius 1) with a window cut out, a visor (radius 0.96) inside it wider
  than the window, and a closed padding shell (radius 0.92) inside both, as DamagedHelmet and
  FlightHelmet nest theirs; low poly: a UV sphere of radius 0.975 between the shell and visor,
  as a decimation averages them.
Every triangle faces outward (counter-clockwise seen from outside).
"""
import math
import os
import sys


def write_obj(path, v, f, vt=None):
    """Writes an OBJ of positions v, triangles f (0-based) and, if given, one vt per vertex."""
    out = ["v %.6f %.6f %.6f" % p for p in v]
    if vt:
        out += ["vt %.6f %.6f" % t for t in vt]
        out += ["f %d/%d %d/%d %d/%d" % (a + 1, a + 1, b + 1, b + 1, c + 1, c + 1) for a, b, c in f]
    else:
        out += ["f %d %d %d" % (a + 1, b + 1, c + 1) for a, b, c in f]
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def sphere(radius_of, nlon, nlat, keep=None):
    """A lat-long sphere: radius_of(direction) gives each vertex's radius, keep(centroid
    direction) drops the triangles it rejects. Returns (v, vt, f)."""
    v, vt, f = [], [], []
    for j in range(nlat + 1):
        th = math.pi * j / nlat
        for i in range(nlon + 1):
            ph = 2 * math.pi * i / nlon
            d = (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph))
            r = radius_of(d)
            v.append((r * d[0], r * d[1], r * d[2]))
            vt.append((i / nlon, 1 - j / nlat))
    for j in range(nlat):
        for i in range(nlon):
            a = j * (nlon + 1) + i
            b, c, d = a + 1, a + nlon + 2, a + nlon + 1
            for tri in ((a, b, c), (a, c, d)):
                if j == 0 and tri == (a, b, c) or j == nlat - 1 and tri == (a, c, d):
                    continue  # the poles' zero-area triangles
                if keep is not None:
                    cx = [sum(v[k][n] for k in tri) / 3 for n in range(3)]
                    norm = math.sqrt(sum(x * x for x in cx)) or 1.0
                    if not keep([x / norm for x in cx]):
                        continue
                f.append(tri)
    return v, vt, f


def box(lo, hi):
    """A closed axis-aligned box from corner lo to corner hi, two triangles a face, outward."""
    v = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = []
    for a, b, c, d in quads:
        f += [(a, b, c), (a, c, d)]
    return v, f


def merge(parts):
    """Concatenates (v, f) parts into one (v, f), re-basing each part's indices."""
    v, f = [], []
    for pv, pf in parts:
        base = len(v)
        v += pv
        f += [(a + base, b + base, c + base) for a, b, c in pf]
    return v, f


def angle(d, e):
    return math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(d, e)))))


def unit(x, y, z):
    n = math.sqrt(x * x + y * y + z * z)
    return (x / n, y / n, z / n)


def sculpt(out):
    eyes = [unit(s * 0.35, 0.25, 1.0) for s in (-1, 1)]
    socket, depth = 0.2, 0.1
    mouth = unit(0.0, -0.35, 1.0)

    def head_radius(d):
        r = 1.0
        for e in eyes:
            a = angle(d, e)
            if a < socket:
                r -= depth * (1 - (a / socket) ** 2)
        return r

    def outside_mouth(d):  # the slit: 0.08 tall, 0.5 wide (in radians about the centre)
        lat = math.asin(d[1]) - math.asin(mouth[1])
        lon = math.atan2(d[0], d[2])
        return not (abs(lat) < 0.04 and abs(lon) < 0.25)

    def lip(d):  # the lips' inner surface, 0.018 under the shell around the slit
        lat = math.asin(d[1]) - math.asin(mouth[1])
        lon = math.atan2(d[0], d[2])
        return abs(lat) < 0.15 and abs(lon) < 0.45 and outside_mouth(d)

    hv, _, hf = sphere(head_radius, 96, 48, outside_mouth)
    iv, _, inner = sphere(lambda d: 0.982, 96, 48, lip)
    parts = [(hv, hf), (iv, [(a, c, b) for a, b, c in inner])]  # the inner lip faces the mouth
    for e in eyes:  # each eye a separate sphere sitting in its socket
        c = tuple(0.9 * x for x in e)
        ev, _, ef = sphere(lambda d: 0.09, 24, 12)
        parts.append(([(c[0] + p[0], c[1] + p[1], c[2] + p[2]) for p in ev], ef))
    lat0 = math.asin(mouth[1])
    for k in range(-6, 7):  # the teeth row on a radius of 0.92, wider than the slit
        lon = 0.07 * k
        r = 0.92 * math.cos(lat0)
        cx, cz, cy = r * math.sin(lon), r * math.cos(lon), 0.92 * math.sin(lat0)
        tv, tf = box((-0.028, -0.035, -0.02), (0.028, 0.035, 0.02))
        co, si = math.cos(lon), math.sin(lon)  # turned to face outward along the row
        parts.append(([(cx + x * co + z * si, cy + y, cz - x * si + z * co) for x, y, z in tv], tf))
    v, f = merge(parts)
    write_obj(os.path.join(out, "sculpt_high.obj"), v, f)
    lv, lvt, lf = sphere(lambda d: 0.99, 32, 16)
    write_obj(os.path.join(out, "sculpt_low.obj"), lv, lf, lvt)


def hardsurface(out):
    parts = [box((-1, -1, -1), (1, 1, 1))]
    gap, t = 0.02, 0.03
    # Panels (centre u, v, half-size su, sv) on faces +Z, +X, -Y and +Y, floating gap off them.
    for axis, sign, panels in ((2, 1, [(-0.45, 0.0, 0.35, 0.7), (0.45, 0.3, 0.3, 0.3)]),
                               (0, 1, [(0.0, 0.0, 0.5, 0.5)]),
                               (1, -1, [(0.2, -0.3, 0.6, 0.25)]),
                               (1, 1, [(-0.4, 0.4, 0.3, 0.3), (0.4, -0.4, 0.3, 0.3)])):
        u_axis, v_axis = [a for a in range(3) if a != axis]
        for cu, cv, su, sv in panels:
            lo, hi = [0.0] * 3, [0.0] * 3
            lo[u_axis], hi[u_axis] = cu - su, cu + su
            lo[v_axis], hi[v_axis] = cv - sv, cv + sv
            near, far = sign * (1 + gap), sign * (1 + gap + t)
            lo[axis], hi[axis] = min(near, far), max(near, far)
            parts.append(box(tuple(lo), tuple(hi)))
    v, f = merge(parts)
    write_obj(os.path.join(out, "hardsurface_high.obj"), v, f)
    # The low poly: the hull alone, its 8 corners shared by the faces (as Blender and most tools
    # export a box: UV seams split only the vt), each face its own square of a 3 x 2 atlas.
    corners = [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    lines = ["v %d %d %d" % c for c in corners]
    faces = []
    for n, q in enumerate(quads):
        u0, v0 = (n % 3) / 3 + 0.01, (n // 3) / 2 + 0.01
        su, sv = 1 / 3 - 0.02, 1 / 2 - 0.02
        lines += ["vt %.6f %.6f" % t for t in ((u0, v0), (u0 + su, v0), (u0 + su, v0 + sv), (u0, v0 + sv))]
        c = [(q[k] + 1, 4 * n + k + 1) for k in range(4)]
        faces += ["f %d/%d %d/%d %d/%d" % (c[0] + c[1] + c[2]), "f %d/%d %d/%d %d/%d" % (c[0] + c[2] + c[3])]
    with open(os.path.join(out, "hardsurface_low.obj"), "w") as fh:
        fh.write("\n".join(lines + faces) + "\n")


def helmet(out):
    front = (0.0, 0.0, 1.0)
    shell = sphere(lambda d: 1.0, 96, 48, lambda d: angle(d, front) > 0.6)
    visor = sphere(lambda d: 0.96, 96, 48, lambda d: angle(d, front) < 0.75)
    padding = sphere(lambda d: 0.92, 64, 32)
    v, f = merge([(p[0], p[2]) for p in (shell, visor, padding)])
    write_obj(os.path.join(out, "helmet_high.obj"), v, f)
    lv, lvt, lf = sphere(lambda d: 0.975, 32, 16)
    write_obj(os.path.join(out, "helmet_low.obj"), lv, lf, lvt)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: python3 tests/real_asset_standins.py OUT")
    os.makedirs(sys.argv[1], exist_ok=True)
    for make in (sculpt, hardsurface, helmet):
        make(sys.argv[1])


if __name__ == "__main__":
    main()
