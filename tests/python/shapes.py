"""Semiregular test meshes made here, not read from anywhere: an icosphere base (162 vertices) deformed by a
seeded smooth radial field, then subdivided 1-to-4 `levels` times and put back on the deformed surface, so
that every level carries wavelet coefficients. Different seeds give different shapes."""

import numpy as np


def midpoint_subdivide(v, f):
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    e.sort(axis=1)
    uniq, inv = np.unique(e, axis=0, return_inverse=True)
    mid = (v[uniq[:, 0]] + v[uniq[:, 1]]) / 2
    n, m = len(v), len(f)
    ab, bc, ca = (n + inv[:m], n + inv[m:2 * m], n + inv[2 * m:])
    a, b, c = f[:, 0], f[:, 1], f[:, 2]
    faces = np.concatenate([np.stack([a, ab, ca], 1), np.stack([ab, b, bc], 1), np.stack([ca, bc, c], 1),
                            np.stack([ab, bc, ca], 1)])
    return np.concatenate([v, mid]), faces


def icosahedron():
    t = (1 + 5 ** 0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], float)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    return v / np.linalg.norm(v, axis=1, keepdims=True), f


def radial(seed):
    rng = np.random.default_rng(seed)
    waves = [(rng.normal(size=3), rng.uniform(0.05, 0.2), rng.uniform(0, 6.3)) for _ in range(6)]
    stretch = rng.uniform(0.6, 1.6, size=3)

    def shape(d):
        r = np.ones(len(d))
        for k, amp, phase in waves:
            r += amp * np.sin(d @ k * 2 + phase)
        return d * r[:, None] * stretch
    return shape


def semiregular(seed, levels=3):
    v, f = icosahedron()
    for _ in range(2):
        v, f = midpoint_subdivide(v, f)
        v /= np.linalg.norm(v, axis=1, keepdims=True)
    shape = radial(seed)
    for _ in range(levels):
        v, f = midpoint_subdivide(v, f)
    # Every vertex on the deformed sphere: directions of the subdivided base, then the radial field.
    d = v / np.linalg.norm(v, axis=1, keepdims=True)
    return shape(d), f.astype(np.int64)
