#!/usr/bin/python3
"""Issue 37 item 5: uniform noise in [-a, a] per coordinate, a = 1e-5 of the mean centroid distance, on the
vertices of a ball holding 10% of them; the share of the ball flagged by plain hwm verify and the farthest
flagged vertex in rings from the ball. Noise applied here, not by hwm."""
import json, math, tempfile, random, subprocess, sys, collections
H = sys.argv[1]
TMP = tempfile.mkdtemp(prefix="hwm_acceptance_")
def run(*a):
    r = subprocess.run([H, *a], capture_output=True, text=True)
    if r.returncode: raise SystemExit(f"{' '.join(a)}: {r.stderr}")
    return r.stdout
def read(p):
    v, f = [], []
    if p.endswith(".obj"):
        for line in open(p):
            w = line.split()
            if w and w[0] == "v": v.append([float(x) for x in w[1:4]])
            elif w and w[0] == "f": f.append([int(x.split("/")[0]) - 1 for x in w[1:4]])
        return v, f
    t = open(p).read().split(); n, m = int(t[1]), int(t[2])
    v = [[float(x) for x in t[4+3*i:7+3*i]] for i in range(n)]; k = 4 + 3*n
    for i in range(m): f.append([int(x) for x in t[k+1:k+4]]); k += 4
    return v, f
def write_off(p, v, f):
    with open(p, "w") as o:
        o.write(f"OFF\n{len(v)} {len(f)} 0\n")
        for x in v: o.write("%.17g %.17g %.17g\n" % tuple(x))
        for t in f: o.write("3 %d %d %d\n" % tuple(t))
print("| mesh | ball vertices | flagged in the ball | share | flagged beyond 3 rings | farthest flagged (rings) |")
print("|---|---|---|---|---|---|")
worst = 1.0; far_total = 0
for m in sys.argv[2:]:
    name = m.split("/")[-1]
    run("embed", m, TMP + "/s_marked.off", "--key", "sens", "--fragile")
    v, f = read(TMP + "/s_marked.off")
    n = len(v)
    c = [sum(x[i] for x in v) / n for i in range(3)]
    mcd = sum(math.dist(x, c) for x in v) / n
    a = float(__import__("os").environ.get("AMP", "1e-5")) * mcd
    adj = collections.defaultdict(set)
    for t in f:
        for i in range(3): adj[t[i]].add(t[(i+1) % 3]); adj[t[(i+1) % 3]].add(t[i])
    for trial, seed in enumerate([1, 2, 3]):
        rng = random.Random(seed)
        centre = v[rng.randrange(n)]
        d = sorted(range(n), key=lambda i: math.dist(v[i], centre))
        ball = set(d[: n // 10])
        w = [list(x) for x in v]
        for i in ball:
            for k in range(3): w[i][k] += rng.uniform(-a, a)
        write_off(TMP + "/s_noisy.off", w, f)
        j = json.loads(run("verify", TMP + "/s_noisy.off", "--key", "sens", "--json"))["fragile"]
        bad = set(j["invalid_vertex_ids"])
        dist = {i: 0 for i in ball}; q = collections.deque(ball)
        while q:
            x = q.popleft()
            for y in adj[x]:
                if y not in dist: dist[y] = dist[x] + 1; q.append(y)
        inside = len(bad & ball); far = sum(1 for i in bad if dist.get(i, 99) > 3)
        farthest = max((dist.get(i, 99) for i in bad), default=0)
        share = inside / len(ball); worst = min(worst, share); far_total += far
        print(f"| {name} (ball {trial + 1}) | {len(ball)} | {inside} | {100 * share:.1f}% | {far} | {farthest} |")
print(f"\nworst share {100 * worst:.1f}%, flagged beyond 3 rings {far_total}")
sys.exit(0 if worst >= 0.95 and far_total == 0 else 1)
