#!/usr/bin/env python3
"""Compares two glTF files as a user checking hwm's output would (tests/cli/cli_assets.sh).

Usage: gltf_compare.py A B [--changed POSITION,NORMAL] [--primitive N[,N...]] [--positions-moved]

Every accessor of A is compared with the accessor of the same index in B element by element (the bytes each
element holds, whatever the bufferView layout), except the attributes named by --changed (POSITION by default) of
primitives N (0 by default, counted over all meshes); the images' bytes, and the JSON of every other part (nodes, meshes, materials, textures,
samplers, animations, skins, scenes, extensions, extras) must be equal. With --positions-moved the changed
accessors must differ somewhere (the mark is there) and keep their count. Prints what differs; exit 1 then.
"""
import json
import struct
import sys
import os
import base64

SIZES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


def load(path):
    data = open(path, "rb").read()
    if data[:4] == b"glTF":
        jl = struct.unpack("<I", data[12:16])[0]
        doc = json.loads(data[20:20 + jl])
        at = 20 + jl
        bins = []
        while at + 8 <= len(data):
            cl, ct = struct.unpack("<I4s", data[at:at + 8])
            if ct == b"BIN\x00":
                bins.append(data[at + 8:at + 8 + cl])
            at += 8 + cl
        glb_bin = bins[0] if bins else b""
    else:
        doc = json.loads(data)
        glb_bin = None
    folder = os.path.dirname(path)
    buffers = []
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri")
        if uri is None:
            buffers.append(glb_bin)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            buffers.append(open(os.path.join(folder, uri), "rb").read())
    return doc, buffers, folder


def elements(doc, buffers, index):
    a = doc["accessors"][index]
    if "bufferView" not in a:
        return None
    v = doc["bufferViews"][a["bufferView"]]
    size = SIZES[a["componentType"]] * COMPONENTS[a["type"]]
    stride = v.get("byteStride", size)
    base = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    buf = buffers[v["buffer"]]
    return [bytes(buf[base + i * stride: base + i * stride + size]) for i in range(a["count"])]


def image_bytes(doc, buffers, folder, i):
    im = doc["images"][i]
    if "bufferView" in im:
        v = doc["bufferViews"][im["bufferView"]]
        return bytes(buffers[v["buffer"]][v.get("byteOffset", 0):v.get("byteOffset", 0) + v["byteLength"]])
    uri = im["uri"]
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    return open(os.path.join(folder, uri), "rb").read()


def main():
    a_path, b_path = sys.argv[1], sys.argv[2]
    changed_names = {"POSITION"}
    moved = "--positions-moved" in sys.argv
    if "--changed" in sys.argv:
        changed_names = set(sys.argv[sys.argv.index("--changed") + 1].split(","))
    A, ab, af = load(a_path)
    B, bb, bf = load(b_path)
    problems = []
    marked = [int(x) for x in sys.argv[sys.argv.index("--primitive") + 1].split(",")] if "--primitive" in sys.argv else [0]
    changed = set()
    flat = [p for m in A.get("meshes", []) for p in m["primitives"]]
    for k in marked:
        for name, acc in flat[k]["attributes"].items():
            if name in changed_names:
                changed.add(acc)
    if len(A.get("accessors", [])) != len(B.get("accessors", [])):
        problems.append("accessor count %d != %d" % (len(A["accessors"]), len(B["accessors"])))
    for i in range(min(len(A["accessors"]), len(B["accessors"]))):
        ea, eb = elements(A, ab, i), elements(B, bb, i)
        ja = {k: v for k, v in A["accessors"][i].items() if k not in ("bufferView", "byteOffset", "min", "max")}
        jb = {k: v for k, v in B["accessors"][i].items() if k not in ("bufferView", "byteOffset", "min", "max")}
        if ja != jb:
            problems.append("accessor %d: %s != %s" % (i, ja, jb))
        if i in changed:
            if moved and ea == eb:
                problems.append("accessor %d (changed) is identical: no mark" % i)
            continue
        if ea != eb:
            n = sum(1 for x, y in zip(ea or [], eb or []) if x != y)
            problems.append("accessor %d: %d of %d elements differ" % (i, n, len(ea or [])))
        if ("min" in A["accessors"][i]) != ("min" in B["accessors"][i]) or A["accessors"][i].get("min") != B["accessors"][i].get("min"):
            problems.append("accessor %d: min/max changed" % i)
    for i in range(len(A.get("images", []))):
        if image_bytes(A, ab, af, i) != image_bytes(B, bb, bf, i):
            problems.append("image %d bytes differ" % i)
    for key in ("nodes", "meshes", "materials", "textures", "samplers", "animations", "skins", "scenes", "scene",
                "extensionsUsed", "extensionsRequired", "extensions", "extras", "cameras"):
        va, vb = A.get(key), B.get(key)
        if key == "meshes" and va and vb:
            pass
        if json.dumps(va, sort_keys=True) != json.dumps(vb, sort_keys=True):
            problems.append("%s differ:\n  %s\n  %s" % (key, json.dumps(va, sort_keys=True)[:300], json.dumps(vb, sort_keys=True)[:300]))
    for p in problems:
        print(p)
    print("%s: %d accessors, %d images compared, %d problem(s)" % (b_path, len(A.get("accessors", [])),
                                                                 len(A.get("images", [])), len(problems)))
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
