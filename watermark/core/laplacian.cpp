// Laplacian smoothing with uniform weights and simultaneous update (Section VII-B, Table V, lambda 0.10), and
// its inverse.
#include "core/laplacian.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "core/error.h"
#include "core/topology.h"

namespace hwm {

namespace {

// The uniform rings of the faces' connectivity (CSR), which both the smoothing and its inverse walk.
Topology::Rings rings_of(const std::vector<Tri>& faces, int vertices) {
  Topology topo;
  topo.build(faces, vertices, false);
  return topo.rings();
}

// Mean of v's ring neighbours in `p`; p[v] itself for a vertex without neighbours (which then never moves).
Vec3 ring_mean(const std::vector<Vec3>& p, const std::vector<int>& offset, const std::vector<int>& neighbour, int v) {
  const int b = offset[v], e = offset[v + 1];
  if (b == e) return p[v];
  Vec3 sum;
  for (int k = b; k < e; ++k) sum += p[neighbour[k]];
  return sum / static_cast<double>(e - b);
}

}  // namespace

void laplacian_smooth(Mesh& mesh, int iterations, double lambda, Progress& progress) {
  const Topology::Rings rings = rings_of(mesh.faces, mesh.num_vertices());
  std::vector<Vec3> next(mesh.points.size());
  for (int it = 0; it < iterations; ++it) {
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const Vec3 p = mesh.points[v];
      next[v] = p + (ring_mean(mesh.points, rings.offset, rings.vertex, v) - p) * lambda;
    }
    mesh.points.swap(next);
    progress.update(0.1 + 0.4 * (it + 1) / iterations);
  }
}

SmoothingInverse::SmoothingInverse(const std::vector<Tri>& faces, int vertices, double lambda) : lambda_(lambda) {
  if (!(lambda > 0 && lambda < 0.5)) throw ParameterError("undoing smoothing needs 0 < lambda < 0.5");
  Topology::Rings rings = rings_of(faces, vertices);
  offset_ = std::move(rings.offset);
  neighbour_ = std::move(rings.vertex);
}

void SmoothingInverse::undo_step(std::vector<Vec3>& points) const {
  const int n = static_cast<int>(points.size());
  const BoundingBox bb = bounding_box(points);
  const double tol = 1e-10 * norm(bb.max - bb.min);
  const std::vector<Vec3> p = points;
  std::vector<Vec3> next(points.size());
  for (int sweep = 0; sweep < 60; ++sweep) {
    // Largest move per block, combined with max (order-independent).
    const double moved = tbb::parallel_reduce(
        tbb::blocked_range<int>(0, n, 4096), 0.0,
        [&](const tbb::blocked_range<int>& r, double m) {
          for (int v = r.begin(); v < r.end(); ++v) {
            next[v] = p[v] + (points[v] - ring_mean(points, offset_, neighbour_, v)) * lambda_;
            const Vec3 d = next[v] - points[v];
            m = std::max({m, std::abs(d.x), std::abs(d.y), std::abs(d.z)});
          }
          return m;
        },
        [](double a, double b) { return std::max(a, b); });
    points.swap(next);
    if (!(moved > tol)) break;
  }
}

}  // namespace hwm
