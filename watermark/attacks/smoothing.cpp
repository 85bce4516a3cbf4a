// Laplacian smoothing with uniform weights and simultaneous update (Section VII-B, Table V, lambda 0.10).
#include "attacks/attacks.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "core/error.h"
#include "core/topology.h"

namespace hwm {

void laplacian_smooth(Mesh& mesh, int iterations, double lambda, Progress& progress) {
  Topology topo;
  topo.build(mesh.faces, mesh.num_vertices(), false);
  const Topology::Rings rings = topo.rings();
  std::vector<Vec3> next(mesh.points.size());
  for (int it = 0; it < iterations; ++it) {
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const int b = rings.offset[v], e = rings.offset[v + 1];
      if (b == e) {
        next[v] = mesh.points[v];
        continue;
      }
      Vec3 sum;
      for (int k = b; k < e; ++k) sum += mesh.points[rings.vertex[k]];
      const Vec3 p = mesh.points[v];
      next[v] = p + (sum / static_cast<double>(e - b) - p) * lambda;
    }
    mesh.points.swap(next);
    progress.update(0.1 + 0.4 * (it + 1) / iterations);
  }
}

SmoothingInverse::SmoothingInverse(const std::vector<Tri>& faces, int vertices, double lambda) : lambda_(lambda) {
  if (!(lambda > 0 && lambda < 0.5)) throw ParameterError("undoing smoothing needs 0 < lambda < 0.5");
  Topology topo;
  topo.build(faces, vertices, false);
  Topology::Rings rings = topo.rings();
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
            const int b = offset_[v], e = offset_[v + 1];
            if (b == e) {
              next[v] = p[v];
              continue;
            }
            Vec3 sum;
            for (int k = b; k < e; ++k) sum += points[neighbour_[k]];
            next[v] = p[v] + (points[v] - sum / static_cast<double>(e - b)) * lambda_;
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
