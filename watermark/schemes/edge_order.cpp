#include "schemes/edge_order.h"

#include <algorithm>
#include <numeric>
#include <tuple>

namespace hwm {

namespace {
double face_perimeter(const Level& l, int f) {
  if (f < 0) return 0;
  const Tri& t = l.faces[f];
  return norm(l.points[t[1]] - l.points[t[0]]) + norm(l.points[t[2]] - l.points[t[1]]) +
         norm(l.points[t[0]] - l.points[t[2]]);
}
}  // namespace

std::vector<int> edges_by_length(const Hierarchy& h, int level) {
  const Level& l = h.levels[level];
  const DetailLevel& d = h.details[level];
  const int ne = static_cast<int>(d.edges.size());
  std::vector<double> len2(ne);
  for (int e = 0; e < ne; ++e) len2[e] = norm2(l.points[d.edges[e][1]] - l.points[d.edges[e][0]]);
  std::vector<int> order(ne);
  std::iota(order.begin(), order.end(), 0);
  auto endpoints = [&](int e) {
    Vec3 a = l.points[d.edges[e][0]], b = l.points[d.edges[e][1]];
    if (std::tie(b.x, b.y, b.z) < std::tie(a.x, a.y, a.z)) std::swap(a, b);
    return std::make_tuple(a.x, a.y, a.z, b.x, b.y, b.z);
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (len2[a] != len2[b]) return len2[a] > len2[b];
    const double pa = face_perimeter(l, d.edge_faces[a][0]) + face_perimeter(l, d.edge_faces[a][1]);
    const double pb = face_perimeter(l, d.edge_faces[b][0]) + face_perimeter(l, d.edge_faces[b][1]);
    if (pa != pb) return pa > pb;
    return endpoints(a) < endpoints(b);
  });
  return order;
}

Vec3 canonical_direction(const Hierarchy& h, int level, int e) {
  const Level& l = h.levels[level];
  const DetailLevel& d = h.details[level];
  const Vec3 a = l.points[d.edges[e][0]], b = l.points[d.edges[e][1]];
  const Vec3 u = normalized(b - a);
  Vec3 n{};
  for (int f : d.edge_faces[e]) {
    if (f < 0) continue;
    const Tri& t = l.faces[f];
    n += cross(l.points[t[1]] - l.points[t[0]], l.points[t[2]] - l.points[t[0]]);
  }
  n = n - u * dot(n, u);
  if (norm2(n) > 0) return normalized(n);
  // Degenerate neighbourhood: the coordinate axis least aligned with the edge, made perpendicular.
  Vec3 axis{1, 0, 0};
  if (std::abs(u.y) < std::abs(u.x)) axis = {0, 1, 0};
  if (std::abs(u.z) < std::abs(axis.x * u.x + axis.y * u.y)) axis = {0, 0, 1};
  return normalized(axis - u * dot(axis, u));
}

}  // namespace hwm
