#include "attacks/subdivision.h"

#include <cmath>
#include <numbers>

#include "core/topology.h"

namespace hwm {

namespace {

Mesh subdivide_once(const Mesh& m, SubdivisionScheme scheme) {
  const int nv = m.num_vertices();
  const int nf = m.num_faces();
  Topology topo;
  topo.build(m.faces, nv, false);
  // One new vertex per edge: half-edge h owns it when h < opp(h) or h is a boundary half-edge.
  std::vector<int> edge_vertex(3 * nf, -1);
  Mesh out;
  out.points = m.points;
  out.points.reserve(nv + 3 * nf / 2 + nf);
  for (int h = 0; h < 3 * nf; ++h) {
    const int o = topo.opp(h);
    if (o >= 0 && o < h) {
      edge_vertex[h] = edge_vertex[o];
      continue;
    }
    const int a = topo.from(h), b = topo.to(h);
    Vec3 p = midpoint(m.points[a], m.points[b]);
    if (scheme == SubdivisionScheme::kLoop && o >= 0) {
      const int c = topo.to(Topology::next(h)), d = topo.to(Topology::next(o));
      p = (m.points[a] + m.points[b]) * 0.375 + (m.points[c] + m.points[d]) * 0.125;
    }
    edge_vertex[h] = static_cast<int>(out.points.size());
    if (o >= 0) edge_vertex[o] = edge_vertex[h];
    out.points.push_back(p);
  }
  if (scheme == SubdivisionScheme::kLoop) {
    std::vector<int> ring;
    for (int v = 0; v < nv; ++v) {
      ring.clear();
      const bool boundary = topo.ring(v, ring);
      const Vec3& p = m.points[v];
      if (boundary) {
        out.points[v] = p * 0.75 + (m.points[ring.front()] + m.points[ring.back()]) * 0.125;
      } else {
        const int n = static_cast<int>(ring.size());
        const double t = 0.375 + 0.25 * std::cos(2 * std::numbers::pi / n);
        const double beta = (0.625 - t * t) / n;
        Vec3 s{};
        for (int w : ring) s += m.points[w];
        out.points[v] = p * (1 - n * beta) + s * beta;
      }
    }
  }
  out.faces.reserve(4 * nf);
  for (int f = 0; f < nf; ++f) {
    const Tri& t = m.faces[f];
    const int m01 = edge_vertex[3 * f], m12 = edge_vertex[3 * f + 1], m20 = edge_vertex[3 * f + 2];
    out.faces.push_back({t[0], m01, m20});
    out.faces.push_back({m01, t[1], m12});
    out.faces.push_back({m20, m12, t[2]});
    out.faces.push_back({m01, m12, m20});
  }
  return out;
}

}  // namespace

Mesh subdivide(const Mesh& mesh, SubdivisionScheme scheme, int iterations) {
  Mesh m = mesh;
  for (int i = 0; i < iterations; ++i) m = subdivide_once(m, scheme);
  return m;
}

}  // namespace hwm
