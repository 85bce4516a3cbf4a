#!/usr/bin/env python3
"""Writes the hand-made seed inputs of the fuzz targets (tests/fuzz/seeds/TARGET/). Run once after
changing it; ./scripts/fuzz adds the small shared meshes to the working corpus at run time."""
import gzip, json, os, struct

HERE = os.path.dirname(os.path.abspath(__file__))

def put(target, name, data):
    d = os.path.join(HERE, 'seeds', target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), 'wb') as f:
        f.write(data if isinstance(data, bytes) else data.encode())

TRI_OFF = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
TET_OFF = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n"
put('fuzz_read_off', 'triangle.off', TRI_OFF)
put('fuzz_read_off', 'tetrahedron.off', TET_OFF)
put('fuzz_read_off', 'counts_on_next_line.off', "OFF\n# comment\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
put('fuzz_read_off', 'coff.off', "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n")
put('fuzz_read_off', 'forged.off', "OFF\n2000000000 1 0\n0 0 0\n")
put('fuzz_read_off', 'specials.off', "OFF\n3 1 0\nnan 0 0\n1e308 -inf 0\n+1 2.e1 -3.5E-2\n3 0 1 2\n")
put('fuzz_read_off', 'short_face.off', "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n3 0 1 2\n")
put('fuzz_read_obj', 'triangle.obj', "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
put('fuzz_read_obj', 'relative_slashes.obj', "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf -4/1/1 -3//1 -2/1\nf 1 3 4\n")
put('fuzz_read_obj', 'polygons_lines_points.obj', "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nl 1 2\np 3\n")
put('fuzz_read_obj', 'utf16le.obj', b'\xff\xfe' + "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".encode('utf-16-le'))
put('fuzz_read_obj', 'utf16be.obj', b'\xfe\xff' + "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".encode('utf-16-be'))
put('fuzz_read_obj', 'bowtie.obj', "v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n")

def ply_header(fmt, nv, nf, extra_vertex='', face_types='uchar int'):
    return (f"ply\nformat {fmt} 1.0\ncomment seed\nelement vertex {nv}\nproperty float x\nproperty float y\n"
            f"property float z\n{extra_vertex}element face {nf}\nproperty list {face_types} vertex_indices\nend_header\n")
put('fuzz_read_ply', 'ascii.ply', ply_header('ascii', 3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put('fuzz_read_ply', 'ascii_colors.ply', ply_header('ascii', 3, 1, 'property uchar red\nproperty uchar green\nproperty uchar blue\n') +
    "0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n")
le = ply_header('binary_little_endian', 3, 1).encode()
for p in [(0, 0, 0), (1, 0, 0), (0, 1, 0)]:
    le += struct.pack('<3f', *p)
le += struct.pack('<B3i', 3, 0, 1, 2)
put('fuzz_read_ply', 'binary_le.ply', le)
be = ply_header('binary_big_endian', 3, 1, face_types='uchar uint').encode()
for p in [(0, 0, 0), (1, 0, 0), (0, 1, 0)]:
    be += struct.pack('>3f', *p)
be += struct.pack('>B3I', 3, 0, 1, 2)
put('fuzz_read_ply', 'binary_be.ply', be)
put('fuzz_read_ply', 'past_vertices.ply', ply_header('ascii', 3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n")
put('fuzz_read_ply', 'forged.ply', ply_header('binary_little_endian', 2000000000, 1).encode() + b'\0' * 16)

put('fuzz_read_stl', 'ascii.stl', "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
    "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
def binary_stl(header, facets):
    s = header.ljust(80, b' ')[:80] + struct.pack('<I', len(facets))
    for f in facets:
        s += struct.pack('<3f', 0, 0, 1) + struct.pack('<9f', *f) + b'\0\0'
    return s
put('fuzz_read_stl', 'binary.stl', binary_stl(b'binary', [(0, 0, 0, 1, 0, 0, 0, 1, 0), (1, 0, 0, 1, 1, 0, 0, 1, 0)]))
put('fuzz_read_stl', 'solid_binary.stl', binary_stl(b'solid made by a CAD tool', [(0, 0, 0, 1, 0, 0, 0, 1, 0)]))
put('fuzz_read_stl', 'collapsed.stl', binary_stl(b'x', [(0, 0, 0, 1, 0, 0, 1, 0, 0)]))

put('fuzz_read_gz', 'triangle.off.gz', gzip.compress(TRI_OFF.encode(), mtime=0))
put('fuzz_read_gz', 'tetrahedron.off.gz', gzip.compress(TET_OFF.encode(), mtime=0))
put('fuzz_read_gz', 'truncated.off.gz', gzip.compress(TET_OFF.encode(), mtime=0)[:-9])
put('fuzz_read_gz', 'two_members.off.gz', gzip.compress(b"OFF\n3 1 0\n", mtime=0) + gzip.compress(b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", mtime=0))

put('fuzz_analysis', 'tetrahedron.bin', bytes([4, 4]) + bytes([5, 0, 0, 5, 20, 0, 5, 0, 20, 5, 0, 0] * 1) + bytes([0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2]))
put('fuzz_analysis', 'specials.bin', bytes([3, 1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 0, 1, 2]))
put('fuzz_analysis', 'random.bin', bytes(range(256)))

put('fuzz_extract', 'untouched.bin', b'')
put('fuzz_extract', 'small_moves.bin', bytes([i % 256 for i in range(0, 512, 3)]))
put('fuzz_extract', 'nan.bin', bytes([7, 128, 9, 127]))

params = {"epsilon_rob": 0.001, "alpha_rob": 0.5, "robust_max_edges": 0, "robust_bits": 64, "hc_level": -1, "G": 10,
          "epsilon_hc": 0.001, "alpha_hc": 0.5, "M": 4, "delta_theta": 30, "delta_r": 0.002, "alpha_theta": 0.5,
          "alpha_r": 0.5, "fragile_tolerance": 0, "max_levels": -1, "precision": 0, "sync": "topology", "ecc": "auto",
          "soft_decoding": True, "robust_primitive": "smoothed", "robust_rings": -1, "unsmooth": 50,
          "unsmooth_lambda": 0.1, "storage": "default",
          "fragile_steps": {"rho": 0.01, "lattice_step": 0.001, "scale": 1.0}}
put('fuzz_params', 'defaults.json', json.dumps(params, indent=1))
put('fuzz_params', 'bad_values.json', json.dumps({"G": 0, "M": -3, "epsilon_rob": "x", "delta_theta": 1e308, "sync": 5}))
put('fuzz_params', 'empty.json', "{}")

# Batch jobs (docs/batch.md) and GUI scripts (docs/viewer.md).
demo_job = {"input": "../assets/bunny_semiregular.off", "output_dir": "out/demo", "key": "hwm demo key",
            "params": {"max_levels": 4, "precision": 6, "epsilon_rob": 19, "G": 40, "M": 32},
            "embed": {"robust": "c0ffee0123456789", "hc_text": "hwm demo", "fragile": True},
            "save_watermarked": "bunny_watermarked.off", "metrics": True, "msdm": False,
            "attacks": [{"name": "noise", "noise": 0.0025, "seed": 1},
                        {"name": "local", "local-noise": 0.002, "center": 4165, "radius": 0.15, "seed": 2},
                        {"name": "cut", "crop": 0.2}, {"name": "smooth", "smooth": 30, "lambda": 0.1}],
            "renders": [{"file": "a.png", "version": "watermarked", "map": "total", "yaw": 30, "range": [0, 1]},
                        {"file": "b.png", "version": "local", "map": "authentication", "colormap": "plasma",
                         "width": 64, "height": 48, "camera": None}]}
put('fuzz_batch', 'demo.json', json.dumps(demo_job, indent=1))
put('fuzz_batch', 'remesh_eval.json', json.dumps({"input": "x.obj", "remesh": {"base_vertices": 200, "levels": 4, "normalize": True},
                                                  "eval": {"roc": False, "roc_runs": 3, "benchmark": False, "threads": 1},
                                                  "reference": "r.off", "description": "d"}))
put('fuzz_batch', 'bad.json', json.dumps({"input": 3, "params": {"G": 0}, "embed": {"robust": "zz"}, "attacks": {}}))
script = [{"action": "open", "file": "m.off"}, {"action": "type", "field": "G", "value": "0"},
          {"action": "params", "params": {"G": 10, "sync": "length"}}, {"action": "embed"},
          {"action": "frames", "count": 3}, {"action": "attack", "attack": {"noise": 0.001, "seed": 2}},
          {"action": "view", "left": "watermarked", "right": "attacked", "map": "authentication", "wireframe": True,
           "colormap": "viridis", "yaw": 10, "pitch": -5},
          {"action": "extract"}, {"action": "extract_reference", "reference": "r.off", "version": "attacked"},
          {"action": "remesh", "base_vertices": 100, "levels": 3}, {"action": "msdm", "on": True},
          {"action": "screenshot", "file": "s.png"}, {"action": "render", "file": "r.png", "width": 32, "height": 32},
          {"action": "save", "version": "watermarked", "file": "w.off"}, {"action": "expect_busy"},
          {"action": "cancel"}, {"action": "quit"}]
put('fuzz_script', 'every_action.json', json.dumps(script, indent=1))
put('fuzz_script', 'bad.json', json.dumps([{"action": "type", "field": "nope"}, {"action": "frames", "count": -1}, 3]))

# glTF binary: a tetrahedron (float positions, uint16 indices), interleaved with a normal, with a UV seam copy,
# an accessor past its buffer, a sparse POSITION, an indices accessor without a bufferView.
def glb(doc, blob):
    js = json.dumps(doc).encode()
    js += b' ' * ((4 - len(js) % 4) % 4)
    blob += b'\0' * ((4 - len(blob) % 4) % 4)
    return (struct.pack('<4sII', b'glTF', 2, 12 + 8 + len(js) + 8 + len(blob)) + struct.pack('<I4s', len(js), b'JSON') + js +
            struct.pack('<I4s', len(blob), b'BIN\0') + blob)

TET = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_F = [0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2]
def tet_doc(pos_view_len, idx_offset, extra_acc=None, prim_extra=None, stride=None):
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "buffers": [{"byteLength": 0}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": pos_view_len},
                           {"buffer": 0, "byteOffset": idx_offset, "byteLength": 24}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
                         {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}]}
    if stride:
        doc["bufferViews"][0]["byteStride"] = stride
    if extra_acc:
        doc["accessors"].append(extra_acc)
    if prim_extra:
        doc["meshes"][0]["primitives"][0].update(prim_extra)
    return doc
pos = b''.join(struct.pack('<3f', *p) for p in TET)
idx = struct.pack('<12H', *TET_F)
def fix(doc, blob):
    doc["buffers"][0]["byteLength"] = len(blob) + (4 - len(blob) % 4) % 4
    return glb(doc, blob)
put('fuzz_read_glb', 'tetrahedron.glb', fix(tet_doc(48, 48), pos + idx))
inter = b''.join(struct.pack('<3f3f', *p, *p) for p in TET)
put('fuzz_read_glb', 'interleaved.glb', fix(tet_doc(96, 96, {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 4, "type": "VEC3"},
                                                {"attributes": {"POSITION": 0, "NORMAL": 2}}, stride=24), inter + idx))
put('fuzz_read_glb', 'past_buffer.glb', fix(tet_doc(48, 48, None, None), pos + idx[:12]))
sparse = tet_doc(48, 48)
sparse["accessors"][0]["sparse"] = {"count": 1, "indices": {"bufferView": 1, "componentType": 5123}, "values": {"bufferView": 0}}
put('fuzz_read_glb', 'sparse.glb', fix(sparse, pos + idx))
no_view = tet_doc(48, 48)
del no_view["accessors"][1]["bufferView"]
put('fuzz_read_glb', 'indices_without_view.glb', fix(no_view, pos + idx))
# draco.glb: tetrahedron.glb through `draco_transcoder -qp 11` (Debian's draco 1.5.5), kept as it was written.
