#!/usr/bin/python3
"""Issue 37 item 3: every untouched hwm embed output, and its re-saves (float32 binary PLY and 6-decimal OBJ
written here, not by hwm) where the mark was made for them, verifies with 0 flags under plain hwm verify."""
import json, math, tempfile, os, struct, subprocess, sys
H = sys.argv[1]
TMP = tempfile.mkdtemp(prefix="hwm_acceptance_")
meshes = sys.argv[2:]
def run(*a):
    r = subprocess.run([H, *a], capture_output=True, text=True)
    if r.returncode: raise SystemExit(f"{' '.join(a)}: {r.stderr}")
    return r.stdout
def read_off(p):
    if p.endswith(".obj"):
        v, f = [], []
        for line in open(p):
            w = line.split()
            if w and w[0] == "v": v.append(tuple(map(float, w[1:4])))
            elif w and w[0] == "f": f.append(tuple(int(x.split("/")[0]) - 1 for x in w[1:4]))
        return v, f
    t = open(p).read().split()
    assert t[0] == "OFF"; n, m = int(t[1]), int(t[2]); v = [tuple(map(float, t[4+3*i:7+3*i])) for i in range(n)]
    k = 4 + 3*n; f = []
    for i in range(m):
        assert t[k] == "3"; f.append(tuple(map(int, t[k+1:k+4]))); k += 4
    return v, f
def write_ply32(p, v, f):
    with open(p, "wb") as o:
        o.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\nproperty float x\nproperty float y\nproperty float z\nelement face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n".encode())
        for x in v: o.write(struct.pack("<3f", *x))
        for t in f: o.write(struct.pack("<B3i", 3, *t))
    return [tuple(struct.unpack("<3f", struct.pack("<3f", *x))) for x in v]
def write_obj6(p, v, f):
    with open(p, "w") as o:
        for x in v: o.write("v %.6f %.6f %.6f\n" % x)
        for t in f: o.write("f %d %d %d\n" % (t[0]+1, t[1]+1, t[2]+1))
    return [tuple(float("%.6f" % c) for c in x) for x in v]
rows = []; bad = 0
for m in meshes:
    name = os.path.basename(m)
    diag = json.loads(run("info", m, "--json"))
    diag = diag["bbox"]["diagonal"]
    opts = [[], ["--precision", "5"], ["--precision", "6"], ["--precision", "7"], ["--storage", "float32"],
            ["--storage", "digits:5"], ["--storage", "digits:6"], ["--storage", "decimals:4"], ["--storage", "decimals:6"],
            ["--fragile-tolerance", "%g" % (1e-5 * diag)], ["--fragile-tolerance", "%g" % (1e-4 * diag)]]
    for o in opts:
        out = TMP + f"/out_{name}.off"
        e = json.loads(run("embed", m, out, "--key", "matrix", "--fragile", "--json", *o))
        steps = e["fragile"]["steps"]
        tol = steps["tolerance"]
        v, f = read_off(out)
        mx = max(abs(c) for x in v for c in x)
        prec = int(o[1]) if o and o[0] == "--precision" else 0
        rounding = 0.5 * 10 ** (math.floor(math.log10(mx)) + 1 - prec) if prec else 0.0
        cases = [("as written", out, 0.0)]
        p32 = TMP + f"/r_{name}.ply"; w = write_ply32(p32, v, f)
        cases.append(("float32 PLY", p32, max(abs(a - b) for x, y in zip(v, w) for a, b in zip(x, y))))
        o6 = TMP + f"/r_{name}.obj"; w = write_obj6(o6, v, f)
        cases.append(("6-decimal OBJ", o6, max(abs(a - b) for x, y in zip(v, w) for a, b in zip(x, y))))
        for label, path, err in cases:
            made_for = math.sqrt(3) * (err + rounding) <= tol
            j = json.loads(run("verify", path, "--key", "matrix", "--json"))["fragile"]
            inv = j["invalid_vertices"]
            ok = inv == 0 if made_for else True
            bad += not ok
            rows.append((name, " ".join(o) or "(default)", label, "yes" if made_for else "no", inv, j["steps_source"], "" if ok else "FAIL"))
for r in rows: print("| " + " | ".join(str(x) for x in r) + " |")
print("failures:", bad)
sys.exit(1 if bad else 0)
