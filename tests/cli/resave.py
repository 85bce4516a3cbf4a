#!/usr/bin/python3
"""Re-saves an OFF as another tool would (not through hwm's writer): `float32` as a binary little-endian PLY
with float coordinates, or `obj6` as an OBJ with 6 decimals. Usage: resave.py float32|obj6 IN.off OUT"""
import struct
import sys

kind, src, dst = sys.argv[1:4]
t = open(src).read().split()
assert t[0] == "OFF", src
n, m = int(t[1]), int(t[2])
v = [tuple(float(x) for x in t[4 + 3 * i:7 + 3 * i]) for i in range(n)]
k = 4 + 3 * n
f = []
for _ in range(m):
    assert t[k] == "3", "triangles only"
    f.append(tuple(int(x) for x in t[k + 1:k + 4]))
    k += 4
if kind == "float32":
    with open(dst, "wb") as o:
        o.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
                 "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n" % (n, m)).encode())
        for p in v:
            o.write(struct.pack("<3f", *p))
        for tri in f:
            o.write(struct.pack("<B3i", 3, *tri))
elif kind == "obj6":
    with open(dst, "w") as o:
        for p in v:
            o.write("v %.6f %.6f %.6f\n" % p)
        for tri in f:
            o.write("f %d %d %d\n" % (tri[0] + 1, tri[1] + 1, tri[2] + 1))
else:
    sys.exit("resave.py: float32 or obj6, not " + kind)
