#!/usr/bin/env python3
"""Textured assets built from a semiregular mesh, as a DCC tool exports them (tests/cli/cli_assets.sh).

Usage: make_assets.py MESH.off OUTDIR

Writes into OUTDIR:
  model.glb      UV-unwrapped (a spherical map whose seam splits the vertices it crosses), smooth normals
                 split at hard edges of one region, an embedded PNG, a material with an extension and extras,
                 a second primitive in the same mesh (its own material), a second mesh (a box) on a node with
                 an animation, an extras block on the scene
  model.gltf     the same as .gltf with model.bin and texture.png beside it
  split.glb      one mesh of two primitives with their own accessors and materials (the faces above and below
                 the median height), as an exporter writes a model with two materials
  model.obj      v/vt/vn faces, groups, smoothing groups, comments, mtllib/usemtl (two materials on two regions),
                 with model.mtl and texture.png
  colored.ply    ASCII PLY with normals, colours with alpha, a quality per vertex, a face property and an
                 extra element
  colored_bin.ply the same in binary little-endian, float coordinates
  soup.obj       the GLB's triangles with every split vertex kept (a soup along the seams)
  soup.ply       a fully unwelded soup (three vertices per face)
Only the standard library: the files are written the way their specifications say, not by hwm.
"""
import json
import math
import os
import struct
import sys
import zlib


def read_off(path):
    with open(path) as f:
        toks = f.read().split()
    assert toks[0] in ("OFF", "COFF")
    nv, nf = int(toks[1]), int(toks[2])
    at = 4
    pts = []
    for _ in range(nv):
        pts.append(tuple(float(t) for t in toks[at:at + 3]))
        at += 3 + (4 if toks[0] == "COFF" else 0)
    faces = []
    for _ in range(nf):
        n = int(toks[at])
        faces.append(tuple(int(t) for t in toks[at + 1:at + 1 + n]))
        at += 1 + n
    return pts, faces


def png(width, height, pixel):
    raw = b"".join(b"\x00" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height))
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit(a):
    n = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
    return (a[0] / n, a[1] / n, a[2] / n) if n > 0 else (0.0, 0.0, 1.0)


def build(pts, faces):
    """Split vertices: one per (position, uv, normal) a face corner uses, as glTF exporters write them."""
    c = tuple(sum(p[k] for p in pts) / len(pts) for k in range(3))
    fn = [unit(cross(sub(pts[b], pts[a]), sub(pts[d], pts[a]))) for a, b, d in faces]
    vn = [[0.0, 0.0, 0.0] for _ in pts]
    for f, (a, b, d) in enumerate(faces):
        for v in (a, b, d):
            for k in range(3):
                vn[v][k] += fn[f][k]
    vn = [unit(n) for n in vn]
    # A hard-edged region: faces whose centroid is above this height get their face normal (flat shading).
    ys = sorted(p[1] for p in pts)
    flat_above = ys[int(len(ys) * 0.9)]

    def uv_of(p, ref_u=None):
        d = sub(p, c)
        u = 0.5 + math.atan2(d[2], d[0]) / (2 * math.pi)
        v = 0.5 - math.asin(max(-1.0, min(1.0, d[1] / (math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2) or 1)))) / math.pi
        if ref_u is not None and abs(u - ref_u) > 0.5:
            u += 1.0 if u < ref_u else -1.0  # the seam: this corner gets a copy with u beyond 1 or below 0
        return (round(u, 6), round(v, 6))

    key_index = {}
    out_pos, out_uv, out_n, out_faces = [], [], [], []
    for f, tri in enumerate(faces):
        ref = uv_of(pts[tri[0]])[0]
        flat = sum(pts[v][1] for v in tri) / 3 > flat_above
        corners = []
        for v in tri:
            uv = uv_of(pts[v], ref)
            n = fn[f] if flat else vn[v]
            n = tuple(round(x, 6) for x in n)
            key = (v, uv, n)
            if key not in key_index:
                key_index[key] = len(out_pos)
                out_pos.append(pts[v])
                out_uv.append(uv)
                out_n.append(n)
            corners.append(key_index[key])
        out_faces.append(tuple(corners))
    return out_pos, out_uv, out_n, out_faces


def pad4(b, fill=b"\x00"):
    return b + fill * ((4 - len(b) % 4) % 4)


def make_gltf(pts, faces, image):
    pos, uv, nrm, tris = build(pts, faces)
    blob = bytearray()
    views, accessors = [], []

    def add(data, target=None, stride=None):
        nonlocal blob
        blob = bytearray(pad4(bytes(blob)))
        v = {"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)}
        if target:
            v["target"] = target
        if stride:
            v["byteStride"] = stride
        blob += data
        views.append(v)
        return len(views) - 1

    def accessor(view, ctype, count, typ, offset=0, **kw):
        a = {"bufferView": view, "componentType": ctype, "count": count, "type": typ}
        if offset:
            a["byteOffset"] = offset
        a.update(kw)
        accessors.append(a)
        return len(accessors) - 1

    # Positions and normals interleaved in one view (stride 24), as many exporters do; UVs in their own.
    inter = b"".join(struct.pack("<3f", *p) + struct.pack("<3f", *n) for p, n in zip(pos, nrm))
    vi = add(inter, 34962, 24)
    f32 = [struct.unpack("<f", struct.pack("<f", x))[0] for p in pos for x in p]
    lo = [min(f32[k::3]) for k in range(3)]
    hi = [max(f32[k::3]) for k in range(3)]
    a_pos = accessor(vi, 5126, len(pos), "VEC3", 0, min=lo, max=hi)
    a_nrm = accessor(vi, 5126, len(pos), "VEC3", 12)
    a_uv = accessor(add(b"".join(struct.pack("<2f", *t) for t in uv), 34962), 5126, len(pos), "VEC2")
    # A custom attribute and a colour per vertex (unsigned bytes, normalized), as a scanner's export has.
    a_col = accessor(add(b"".join(struct.pack("<4B", int(255 * abs(n[0])), int(255 * abs(n[1])), 128, 255) for n in nrm), 34962),
                     5121, len(pos), "VEC4", normalized=True)
    a_cus = accessor(add(b"".join(struct.pack("<f", i * 0.5) for i in range(len(pos))), 34962), 5126, len(pos), "SCALAR")
    a_idx = accessor(add(b"".join(struct.pack("<3I", *t) for t in tris), 34963), 5125, len(tris) * 3, "SCALAR")
    # The second primitive: a small triangle pair away from the model, uint16 indices.
    quad = [(2.0, 0, 0), (2.1, 0, 0), (2.1, 0.1, 0), (2.0, 0.1, 0)]
    a_qpos = accessor(add(b"".join(struct.pack("<3f", *p) for p in quad), 34962), 5126, 4, "VEC3",
                      min=[2.0, 0.0, 0.0], max=[2.1, 0.1, 0.0])
    a_qidx = accessor(add(struct.pack("<6H", 0, 1, 2, 0, 2, 3), 34963), 5123, 6, "SCALAR")
    # The box: another mesh on another node.
    box = [(x, y, z) for x in (-3.0, -2.5) for y in (0.0, 0.5) for z in (0.0, 0.5)]
    bf = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4),
          (1, 5, 7), (1, 7, 3)]
    a_bpos = accessor(add(b"".join(struct.pack("<3f", *p) for p in box), 34962), 5126, 8, "VEC3",
                      min=[-3.0, 0.0, 0.0], max=[-2.5, 0.5, 0.5])
    a_bidx = accessor(add(b"".join(struct.pack("<3B", *t) for t in bf), 34963), 5121, 36, "SCALAR")
    # An animation of the box node: two keys of translation.
    a_time = accessor(add(struct.pack("<2f", 0.0, 1.0)), 5126, 2, "SCALAR", min=[0.0], max=[1.0])
    a_tr = accessor(add(struct.pack("<6f", 0, 0, 0, 0, 1, 0)), 5126, 2, "VEC3")
    img_view = add(image)
    gltf = {
        "asset": {"version": "2.0", "generator": "make_assets.py (a DCC-like exporter)"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1], "extras": {"owner": "ACME", "id": 17}}],
        "nodes": [{"mesh": 0, "name": "model"}, {"mesh": 1, "name": "box", "translation": [0.0, 0.0, 0.0]}],
        "meshes": [{"name": "model", "primitives": [
            {"attributes": {"POSITION": a_pos, "NORMAL": a_nrm, "TEXCOORD_0": a_uv, "COLOR_0": a_col, "_CUSTOM": a_cus},
             "indices": a_idx, "material": 0, "mode": 4},
            {"attributes": {"POSITION": a_qpos}, "indices": a_qidx, "material": 1}]},
            {"name": "box", "primitives": [{"attributes": {"POSITION": a_bpos}, "indices": a_bidx}]}],
        "materials": [
            {"name": "skin", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.1},
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0}}, "extras": {"note": "kept"}},
            {"name": "plain", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0]}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987}],
        "images": [{"bufferView": img_view, "mimeType": "image/png", "name": "texture"}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
                        "samplers": [{"input": a_time, "output": a_tr, "interpolation": "LINEAR"}]}],
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "bufferViews": views,
        "accessors": accessors,
        "buffers": [{"byteLength": len(pad4(bytes(blob)))}],
    }
    return gltf, pad4(bytes(blob)), (pos, uv, nrm, tris)


def make_split(pts, faces):
    """One mesh, two primitives with their own accessors and materials: the faces above and below the median
    height, as an exporter writes a model with two materials."""
    pos, uv, nrm, tris = build(pts, faces)
    heights = sorted(sum(pos[i][1] for i in t) for t in tris)
    median = heights[len(heights) // 2]
    blob = bytearray()
    views, accessors, prims = [], [], []

    def add(data, target):
        nonlocal blob
        blob = bytearray(pad4(bytes(blob)))
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob += data
        return len(views) - 1
    for k, part in enumerate([[t for t in tris if sum(pos[i][1] for i in t) >= median],
                              [t for t in tris if sum(pos[i][1] for i in t) < median]]):
        used = sorted({i for t in part for i in t})
        local = {v: n for n, v in enumerate(used)}
        p32 = [struct.unpack("<3f", struct.pack("<3f", *pos[v])) for v in used]
        acc = len(accessors)
        accessors.append({"bufferView": add(b"".join(struct.pack("<3f", *q) for q in p32), 34962), "componentType": 5126,
                          "count": len(used), "type": "VEC3", "min": [min(q[c] for q in p32) for c in range(3)],
                          "max": [max(q[c] for q in p32) for c in range(3)]})
        accessors.append({"bufferView": add(b"".join(struct.pack("<3f", *nrm[v]) for v in used), 34962), "componentType": 5126,
                          "count": len(used), "type": "VEC3"})
        accessors.append({"bufferView": add(b"".join(struct.pack("<2f", *uv[v]) for v in used), 34962), "componentType": 5126,
                          "count": len(used), "type": "VEC2"})
        accessors.append({"bufferView": add(b"".join(struct.pack("<3I", *(local[i] for i in t)) for t in part), 34963),
                          "componentType": 5125, "count": 3 * len(part), "type": "SCALAR"})
        prims.append({"attributes": {"POSITION": acc, "NORMAL": acc + 1, "TEXCOORD_0": acc + 2}, "indices": acc + 3, "material": k})
    gltf = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"name": "two materials", "primitives": prims}],
            "materials": [{"name": "upper", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.3, 0.2, 1]}},
                          {"name": "lower", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.3, 0.9, 1]}}],
            "bufferViews": views, "accessors": accessors, "buffers": [{"byteLength": len(pad4(bytes(blob)))}]}
    return gltf, pad4(bytes(blob))


def write_glb(path, gltf, blob):
    js = pad4(json.dumps(gltf, separators=(",", ":")).encode(), b" ")
    total = 12 + 8 + len(js) + 8 + len(blob)
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(blob), b"BIN\x00") + blob)


def main():
    mesh, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    pts, faces = read_off(mesh)
    image = png(64, 32, lambda x, y: ((x * 4) % 256, (y * 8) % 256, 90))
    gltf, blob, (pos, uv, nrm, tris) = make_gltf(pts, faces, image)
    write_glb(os.path.join(out, "model.glb"), gltf, blob)
    write_glb(os.path.join(out, "split.glb"), *make_split(pts, faces))
    # The .gltf: the buffer in model.bin, the image as texture.png beside it.
    g = json.loads(json.dumps(gltf))
    g["buffers"][0]["uri"] = "model.bin"
    img_view = g["images"][0].pop("bufferView")
    g["images"][0].pop("mimeType")
    g["images"][0]["uri"] = "texture.png"
    with open(os.path.join(out, "model.gltf"), "w") as f:
        json.dump(g, f, indent=2)
    with open(os.path.join(out, "model.bin"), "wb") as f:
        f.write(blob)
    with open(os.path.join(out, "texture.png"), "wb") as f:
        f.write(image)
    assert img_view >= 0
    # The OBJ: positions shared, uv and normals indexed apart (v/vt/vn), as DCC tools write it.
    uvs, uv_index = [], {}
    ns, n_index = [], {}
    lines = ["# exported by make_assets.py", "mtllib model.mtl", "o model", "g body", "s 1"]
    lines += ["v %r %r %r" % p for p in pts]
    fl = []
    for t in tris:
        corner = []
        for i in t:
            if uv[i] not in uv_index:
                uv_index[uv[i]] = len(uvs) + 1
                uvs.append(uv[i])
            if nrm[i] not in n_index:
                n_index[nrm[i]] = len(ns) + 1
                ns.append(nrm[i])
            corner.append((None, uv_index[uv[i]], n_index[nrm[i]]))
        fl.append(corner)
    # Position index of each split vertex: its original vertex.
    where = {}
    for v, p in enumerate(pts):
        where.setdefault(p, v + 1)
    lines += ["vt %r %r" % t for t in uvs]
    lines += ["vn %r %r %r" % n for n in ns]
    # Two materials on two regions, as a DCC tool assigns them: the faces below the median height get the second.
    heights = sorted(sum(pos[i][1] for i in t) for t in tris)
    median = heights[len(heights) // 2]
    upper = [(t, c) for t, c in zip(tris, fl) if sum(pos[i][1] for i in t) >= median]
    lower = [(t, c) for t, c in zip(tris, fl) if sum(pos[i][1] for i in t) < median]
    lines += ["usemtl skin"]
    for k, (t, corner) in enumerate(upper + lower):
        if k == len(upper):
            lines += ["g body_lower", "s off", "usemtl skin2", "# the lower half"]
        lines.append("f " + " ".join("%d/%d/%d" % (where[pos[i]], c[1], c[2]) for i, c in zip(t, corner)))
    with open(os.path.join(out, "model.obj"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(out, "model.mtl"), "w") as f:
        f.write("newmtl skin\nKd 1 1 1\nmap_Kd texture.png\nnewmtl skin2\nKd 0.8 0.8 0.8\nmap_Kd texture.png\n")
    # Coloured PLYs.
    vn = {}
    for i, p in enumerate(pos):
        vn.setdefault(p, nrm[i])
    head = ["ply", None, "comment scanner export", "element vertex %d" % len(pts), None, None, None,
            "property float nx", "property float ny", "property float nz",
            "property uchar red", "property uchar green", "property uchar blue", "property uchar alpha",
            "property float quality", "element face %d" % len(faces), "property list uchar int vertex_indices",
            "property uchar flags", "element material 1", "property uchar id"]
    ascii_head = list(head)
    ascii_head[1] = "format ascii 1.0"
    ascii_head[4:7] = ["property double x", "property double y", "property double z"]
    body = []
    for i, p in enumerate(pts):
        n = vn.get(p, (0.0, 0.0, 1.0))
        body.append("%r %r %r %g %g %g %d %d %d 255 %g" % (p + n + (i % 256, (i * 7) % 256, 200, i * 0.25)))
    for k, f in enumerate(faces):
        body.append("3 %d %d %d %d" % (f + (k % 4,)))
    body.append("7")
    with open(os.path.join(out, "colored.ply"), "w") as f:
        f.write("\n".join(ascii_head + ["end_header"] + body) + "\n")
    bin_head = list(head)
    bin_head[1] = "format binary_little_endian 1.0"
    bin_head[4:7] = ["property float x", "property float y", "property float z"]
    data = bytearray()
    for i, p in enumerate(pts):
        n = vn.get(p, (0.0, 0.0, 1.0))
        data += struct.pack("<3f3f4Bf", *p, *n, i % 256, (i * 7) % 256, 200, 255, i * 0.25)
    for k, f in enumerate(faces):
        data += struct.pack("<B3iB", 3, *f, k % 4)
    data += struct.pack("<B", 7)
    with open(os.path.join(out, "colored_bin.ply"), "wb") as f:
        f.write(("\n".join(bin_head + ["end_header"]) + "\n").encode() + bytes(data))
    # Soups.
    with open(os.path.join(out, "soup.obj"), "w") as f:
        f.write("".join("v %r %r %r\n" % struct.unpack("<3f", struct.pack("<3f", *p)) for p in pos))
        f.write("".join("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in tris))
    with open(os.path.join(out, "soup.ply"), "w") as f:
        f.write("ply\nformat ascii 1.0\nelement vertex %d\nproperty double x\nproperty double y\nproperty double z\n"
                "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % (3 * len(faces), len(faces)))
        f.write("".join("%r %r %r\n" % pts[v] for t in faces for v in t))
        f.write("".join("3 %d %d %d\n" % (3 * k, 3 * k + 1, 3 * k + 2) for k in range(len(faces))))


if __name__ == "__main__":
    main()
