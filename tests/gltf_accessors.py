"""gltf_accessors.py - reads a written model.gltf's accessors for the CLI tests' checks.

load(path) -> (doc, read): doc the glTF's JSON, read(i) accessor i's elements as tuples (float,
u16 and u32 components; the buffer is the file's first, beside it)."""
import json
import os
import struct


def load(path):
    doc = json.load(open(path))
    buf = open(os.path.join(os.path.dirname(path), doc["buffers"][0]["uri"]), "rb").read()

    def read(i):
        acc = doc["accessors"][i]
        view = doc["bufferViews"][acc["bufferView"]]
        n = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
        fmt = {5126: "f", 5123: "H", 5125: "I"}[acc["componentType"]]
        off = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        vals = struct.unpack_from("<%d%s" % (n * acc["count"], fmt), buf, off)
        return [vals[k * n:(k + 1) * n] for k in range(acc["count"])]

    return doc, read
