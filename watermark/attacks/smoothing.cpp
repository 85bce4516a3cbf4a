// Laplacian smoothing with uniform weights and simultaneous update (Section VII-B, Table V, lambda 0.10).
#include "attacks/attacks.h"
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

}  // namespace hwm
