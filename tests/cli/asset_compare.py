#!/usr/bin/env python3
"""Checks that B is A with only its vertex coordinates changed (tests/cli/cli_assets.sh).

Usage: asset_compare.py A B     (OBJ, ASCII PLY or binary little-endian PLY with fixed-size vertex records)

OBJ: every line but the `v` lines is byte-identical, and each `v` line keeps what follows its three
coordinates. PLY: the header is byte-identical, every vertex property but x, y and z and every other element
is unchanged (ASCII: token for token; binary: byte for byte). The coordinates must differ somewhere (the
mark is there). Prints what differs; exit 1 then.
"""
import sys


def ply_header(data):
    end = data.index(b"end_header") + len(b"end_header")
    while data[end:end + 1] in (b"\r", b"\n"):
        end += 1
    lines = data[:end].decode().split("\n")
    elements = []
    fmt = None
    for line in lines:
        t = line.split()
        if not t:
            continue
        if t[0] == "format":
            fmt = t[1]
        elif t[0] == "element":
            elements.append([t[1], int(t[2]), []])
        elif t[0] == "property":
            elements[-1][2].append(t[1:])
    return data[:end], fmt, elements, end


SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2, "uint16": 2, "int": 4,
         "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8}


def main():
    a, b = sys.argv[1], sys.argv[2]
    A, B = open(a, "rb").read(), open(b, "rb").read()
    problems = []
    moved = 0
    if a.endswith(".obj"):
        la, lb = A.decode().split("\n"), B.decode().split("\n")
        if len(la) != len(lb):
            problems.append("line count %d != %d" % (len(la), len(lb)))
        for n, (x, y) in enumerate(zip(la, lb)):
            if x.startswith("v "):
                tx, ty = x.split(), y.split()
                if not y.startswith("v ") or tx[4:] != ty[4:]:
                    problems.append("line %d: %r -> %r" % (n + 1, x[:80], y[:80]))
                moved += tx[1:4] != ty[1:4]
            elif x != y:
                problems.append("line %d: %r -> %r" % (n + 1, x[:80], y[:80]))
    else:
        ha, fmt, elements, end_a = ply_header(A)
        hb, _, _, end_b = ply_header(B)
        if ha != hb:
            problems.append("headers differ")
        if fmt == "ascii":
            la, lb = A[end_a:].decode().split("\n"), B[end_b:].decode().split("\n")
            nv = elements[0][1] if elements[0][0] == "vertex" else 0
            xyz = [i for i, p in enumerate(elements[0][2]) if p[-1] in ("x", "y", "z")]
            for n, (x, y) in enumerate(zip(la, lb)):
                if n < nv:
                    tx, ty = x.split(), y.split()
                    if [t for i, t in enumerate(tx) if i not in xyz] != [t for i, t in enumerate(ty) if i not in xyz]:
                        problems.append("vertex %d: %r -> %r" % (n, x[:80], y[:80]))
                    moved += [tx[i] for i in xyz] != [ty[i] for i in xyz]
                elif x != y:
                    problems.append("line %d after the header differs" % (n + 1))
            if len(la) != len(lb):
                problems.append("line count differs")
        else:
            assert elements[0][0] == "vertex"
            props = elements[0][2]
            assert all(p[0] != "list" for p in props), "vertex lists are not supported here"
            size = sum(SIZES[p[0]] for p in props)
            skip = []
            at = 0
            for p in props:
                if p[-1] in ("x", "y", "z"):
                    skip.append((at, at + SIZES[p[0]]))
                at += SIZES[p[0]]
            nv = elements[0][1]
            if len(A) - end_a != len(B) - end_b:
                problems.append("body sizes differ")
            for v in range(nv):
                ra = A[end_a + v * size:end_a + (v + 1) * size]
                rb = B[end_b + v * size:end_b + (v + 1) * size]
                keep_a = b"".join(ra[e:s] for e, s in [(0, skip[0][0])] + [(skip[i][1], skip[i + 1][0]) for i in range(len(skip) - 1)] + [(skip[-1][1], size)])
                keep_b = b"".join(rb[e:s] for e, s in [(0, skip[0][0])] + [(skip[i][1], skip[i + 1][0]) for i in range(len(skip) - 1)] + [(skip[-1][1], size)])
                if keep_a != keep_b:
                    problems.append("vertex %d: a property other than x, y, z changed" % v)
                moved += ra != rb
            if A[end_a + nv * size:] != B[end_b + nv * size:]:
                problems.append("the elements after the vertices differ")
    if moved == 0:
        problems.append("no coordinate moved: no mark")
    for p in problems[:20]:
        print(p)
    print("%s: %d vertices moved, %d problem(s)" % (b, moved, len(problems)))
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
