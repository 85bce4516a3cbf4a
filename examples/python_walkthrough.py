#!/usr/bin/python3
"""The walk-through of docs/python.md, as one script: load, embed, look at the distortion, attack, extract.

    PYTHONPATH=build/python /usr/bin/python3 examples/python_walkthrough.py [OUT.png]
"""
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import hwm

root = Path(__file__).resolve().parents[1]
out_png = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "docs" / "images" / "python_distortion.png"

# 1. Load: NumPy arrays, float64 (n, 3) and int64 (m, 3).
mesh = hwm.read_mesh(root / "assets" / "bunny_semiregular.off")
print(mesh, hwm.info(mesh)["levels"], "levels")

# 2. Embed the three marks; the report is `hwm embed --json`'s.
marked = hwm.embed(mesh, key="walk-through key", robust_text="(c) ACME", hc_text="licence 42", fragile=True,
                   progress=lambda f, phase: print(f"\r  {phase} {f:4.0%}", end="") or True)
print("\nrobust on", marked.report["robust"]["edges_used"], "edges; high-capacity",
      marked.report["high_capacity"]["used_bits"], "bits; fragile", marked.report["fragile"]["edges"], "edges")

# 3. Where the distortion went: per-vertex displacement, relative to the bounding-box diagonal.
diagonal = np.linalg.norm(mesh.vertices.max(0) - mesh.vertices.min(0))
moved = np.linalg.norm(marked.vertices - mesh.vertices, axis=1) / diagonal
d = hwm.metrics(mesh, marked.mesh, no_msdm2=True)
print(f"MRMS {d['mrms_relative']:.2e} of the diagonal, MSDM {d['msdm']:.3f}, largest move {moved.max():.2e}")

# 4. Attack: noise keeps the connectivity, decimation does not.
noisy = hwm.attack(marked.mesh, noise=0.001, seed=1)
decimated = hwm.attack(marked.mesh, simplify=0.3)

# 5. Extract: blind after the noise, informed (with the marked mesh as reference) after the decimation.
x = hwm.extract(noisy.mesh, key="walk-through key")
print("after noise:", x["robust"].get("text"), "intact" if x["robust"]["intact"] else "not intact",
      "| fragile flags", x["fragile"]["invalid_vertices"], "vertices")
y = hwm.extract(decimated.mesh, key="walk-through key", reference=marked.mesh)
print("after decimation to 30%:", y["robust"].get("text"), "intact" if y["robust"]["intact"] else "not intact")

# 6. Plot the distortion: the vertices coloured by how far the marks moved them, and the histogram.
fig = plt.figure(figsize=(10, 4.2))
ax = fig.add_subplot(1, 2, 1)
v = mesh.vertices
order = np.argsort(v[:, 2])  # far vertices first, near ones on top
sc = ax.scatter(v[order, 0], v[order, 1], c=moved[order], s=1.5, cmap="inferno")
ax.set_aspect("equal")
ax.set_axis_off()
ax.set_title("displacement of the three marks")
fig.colorbar(sc, ax=ax, label="of the bounding-box diagonal", format="%.1e")
ax = fig.add_subplot(1, 2, 2)
ax.hist(moved, bins=80, color="#c04020")
ax.set_yscale("log")
ax.set_xlabel("displacement / diagonal")
ax.set_ylabel("vertices")
ax.set_title(f"MRMS {d['mrms_relative']:.1e}, MSDM {d['msdm']:.3f}")
fig.tight_layout()
out_png.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out_png, dpi=90)
print("plot:", out_png)
