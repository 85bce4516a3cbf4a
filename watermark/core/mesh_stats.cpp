#include "core/mesh_stats.h"

#include <algorithm>

#include "core/topology.h"

namespace hwm {

double mean_distance_to_center(const std::vector<Vec3>& points) {
  if (points.empty()) return 0;
  Vec3 c;
  for (const Vec3& p : points) c += p;
  c = c / static_cast<double>(points.size());
  double d = 0;
  for (const Vec3& p : points) d += norm(p - c);
  return d / static_cast<double>(points.size());
}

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
