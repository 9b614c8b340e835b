"""parts_fixture.py - multi-part meshes for bake groups (tests/cli_groups.sh, bench/bake_groups.sh).

A part is a UV sphere (lat-long grid) with its UVs in one rectangle of the atlas; a file holds
parts one after another, each under an OBJ `o`/`g` line or a glTF node."""
import base64
import json
import math
import struct


def sphere(centre, r, nlon, nlat, uv_box):
    """Vertices, UVs (v up, as OBJ stores them) and triangles of a sphere of radius r at centre
    (x, z), its UVs filling uv_box (u0, v0, u1, v1) with a 2% margin."""
    u0, v0, u1, v1 = uv_box
    v, vt, f = [], [], []
    for j in range(nlat + 1):
        th = math.pi * j / nlat
        for i in range(nlon + 1):
            ph = 2 * math.pi * i / nlon
            v.append((centre[0] + r * math.sin(th) * math.cos(ph), r * math.cos(th),
                      centre[1] + r * math.sin(th) * math.sin(ph)))
            vt.append((u0 + (u1 - u0) * (0.02 + 0.96 * i / nlon), v0 + (v1 - v0) * (0.02 + 0.96 * (1 - j / nlat))))
    for j in range(nlat):
        for i in range(nlon):
            a = j * (nlon + 1) + i
            b = a + nlon + 1
            if j > 0:
                f.append((a, a + 1, b))
            if j < nlat - 1:
                f.append((a + 1, b + 1, b))
    return v, vt, f


def write_obj(path, parts, keyword="o", uvs=True):
    """parts: (name, (v, vt, f)) in order, each under `keyword name` (no line for name None)."""
    with open(path, "w") as out:
        base = 0
        for name, (v, vt, f) in parts:
            if name is not None:
                out.write(f"{keyword} {name}\n")
            out.writelines("v %.9g %.9g %.9g\n" % p for p in v)
            if uvs:
                out.writelines("vt %.9g %.9g\n" % t for t in vt)
                out.writelines("f " + " ".join(f"{base + k + 1}/{base + k + 1}" for k in tri) + "\n" for tri in f)
            else:
                out.writelines("f " + " ".join(str(base + k + 1) for k in tri) + "\n" for tri in f)
            base += len(v)


def write_gltf(path, parts, name_nodes=True):
    """One node and mesh per part, the name on the node (name_nodes) or on its mesh."""
    blob, views, accessors, meshes, nodes = b"", [], [], [], []
    for name, (v, vt, f) in parts:
        for data, comps, kind in ((v, 3, "VEC3"), ([(t[0], 1 - t[1]) for t in vt], 2, "VEC2")):
            off = len(blob)
            blob += b"".join(struct.pack("<%df" % comps, *p) for p in data)
            views.append({"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off})
            acc = {"bufferView": len(views) - 1, "componentType": 5126, "count": len(data), "type": kind}
            if comps == 3:
                acc["min"] = [min(p[c] for p in data) for c in range(3)]
                acc["max"] = [max(p[c] for p in data) for c in range(3)]
            accessors.append(acc)
        off = len(blob)
        blob += b"".join(struct.pack("<3I", *t) for t in f)
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5125, "count": 3 * len(f), "type": "SCALAR"})
        n = len(accessors)
        mesh = {"primitives": [{"attributes": {"POSITION": n - 3, "TEXCOORD_0": n - 2}, "indices": n - 1}]}
        node = {"mesh": len(meshes)}
        (node if name_nodes else mesh)["name"] = name
        meshes.append(mesh)
        nodes.append(node)
    gltf = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}],
            "nodes": nodes, "meshes": meshes, "accessors": accessors, "bufferViews": views,
            "buffers": [{"byteLength": len(blob),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}]}
    with open(path, "w") as out:
        json.dump(gltf, out)
