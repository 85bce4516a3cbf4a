#!/usr/bin/env python3
"""Writes a glTF file's first primitive as another tool would export its triangles (tests/cli/cli_assets.sh).

Usage: gltf_soup.py IN.glb OUT.obj|OUT.ply [--unwelded] [--draco-view OUT.drc]

OUT.obj / OUT.ply: the primitive's vertices as the file stores them (every vertex split along UV seams and
hard edges kept, float32 positions printed with 9 significant digits) and its triangles; with --unwelded,
three vertices per triangle (a full soup). --draco-view writes the bytes of the primitive's
KHR_draco_mesh_compression bufferView, for draco_decoder. Only the standard library.
"""
import json
import struct
import sys

from gltf_compare import elements, load


def main():
    src, out = sys.argv[1], sys.argv[2]
    doc, buffers, _ = load(src)
    prim = doc["meshes"][0]["primitives"][0]
    if "--draco-view" in sys.argv:
        v = doc["bufferViews"][prim["extensions"]["KHR_draco_mesh_compression"]["bufferView"]]
        start = v.get("byteOffset", 0)
        with open(sys.argv[sys.argv.index("--draco-view") + 1], "wb") as f:
            f.write(buffers[v["buffer"]][start:start + v["byteLength"]])
        return
    pos = [struct.unpack("<3f", e) for e in elements(doc, buffers, prim["attributes"]["POSITION"])]
    ctype = doc["accessors"][prim["indices"]]["componentType"]
    fmt = {5121: "<B", 5123: "<H", 5125: "<I"}[ctype]
    idx = [struct.unpack(fmt, e)[0] for e in elements(doc, buffers, prim["indices"])]
    tris = [tuple(idx[i:i + 3]) for i in range(0, len(idx), 3)]
    if "--unwelded" in sys.argv:
        pos = [pos[v] for t in tris for v in t]
        tris = [(3 * k, 3 * k + 1, 3 * k + 2) for k in range(len(tris))]
    if out.endswith(".obj"):
        with open(out, "w") as f:
            f.write("".join("v %.9g %.9g %.9g\n" % p for p in pos))
            f.write("".join("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in tris))
    else:
        with open(out, "w") as f:
            f.write("ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % (len(pos), len(tris)))
            f.write("".join("%.9g %.9g %.9g\n" % p for p in pos))
            f.write("".join("3 %d %d %d\n" % t for t in tris))


if __name__ == "__main__":
    main()
