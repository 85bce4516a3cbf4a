#include "core/mesh_stats.h"

#include <algorithm>

#include "core/topology.h"

namespace hwm {

double mean_edge_length(const std::vector<Vec3>& points, const std::vector<std::array<int, 2>>& edges) {
  if (edges.empty()) return 0;
  double sum = 0;
  for (const auto& e : edges) sum += norm(points[e[1]] - points[e[0]]);
  return sum / static_cast<double>(edges.size());
}

std::vector<std::array<int, 2>> unique_edges(const std::vector<Tri>& faces, int num_vertices) {
  std::vector<std::array<int, 2>> edges;
  edges.reserve(faces.size() * 3 / 2 + 16);
  std::vector<std::vector<int>> seen(num_vertices);
  for (const Tri& t : faces) {
    for (int i = 0; i < 3; ++i) {
      int a = t[i], b = t[(i + 1) % 3];
      if (a > b) std::swap(a, b);
      auto& s = seen[a];
      if (std::find(s.begin(), s.end(), b) == s.end()) {
        s.push_back(b);
        edges.push_back({a, b});
      }
    }
  }
  return edges;
}

MeshStats mesh_stats(const Mesh& mesh, const Hierarchy& h) {
  MeshStats s;
  s.vertices = mesh.num_vertices();
  s.faces = mesh.num_faces();
  Topology topo;
  topo.build(mesh.faces, s.vertices, false);
  s.edges = topo.count_edges();
  s.boundary_loops = topo.count_boundary_loops();
  s.components = topo.count_components();
  const int chi = s.vertices - s.edges + s.faces;
  s.genus = (2 * s.components - s.boundary_loops - chi) / 2;
  s.bbox = bounding_box(mesh.points);
  s.levels = h.num_levels();
  s.semiregular = s.levels > 0;
  s.reason = h.stop_reason;
  for (int j = 0; j <= s.levels; ++j) {
    LevelStats ls;
    ls.level = j;
    ls.vertices = static_cast<int>(h.levels[j].points.size());
    ls.faces = static_cast<int>(h.levels[j].faces.size());
    // Edges of level j >= 1 are exactly the WCV supports stored in details[j].
    const std::vector<std::array<int, 2>> level_edges =
        j >= 1 ? h.details[j].edges : unique_edges(h.levels[0].faces, s.vertices);
    ls.edges = static_cast<int>(level_edges.size());
    ls.mean_edge_length = mean_edge_length(h.levels[j].points, level_edges);
    s.per_level.push_back(ls);
  }
  const Level& base = h.levels[s.levels];
  Topology bt;
  bt.build(base.faces, static_cast<int>(base.points.size()), false);
  std::vector<int> ring;
  for (int v = 0; v < static_cast<int>(base.points.size()); ++v) {
    ring.clear();
    bt.ring(v, ring);
    ++s.base_valence_histogram[static_cast<int>(ring.size())];
  }
  return s;
}

void normalize_to_unit_sphere(Mesh& mesh) {
  const Vec3 c = bounding_box(mesh.points).center();
  double r2 = 0;
  for (Vec3& p : mesh.points) {
    p = p - c;
    r2 = std::max(r2, norm2(p));
  }
  const double r = std::sqrt(r2);
  if (r > 0)
    for (Vec3& p : mesh.points) p = p / r;
}

}  // namespace hwm
