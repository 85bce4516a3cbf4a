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

std::vector<int> edges_by_traversal(const Hierarchy& h, int level, int seed, bool reversed) {
  const Level& l = h.levels[level];
  const DetailLevel& d = h.details[level];
  const int ne = static_cast<int>(d.edges.size()), nf = static_cast<int>(l.faces.size());
  // face_edge[f][i]: the edge between corners i and i + 1 of face f.
  std::vector<std::array<int, 3>> face_edge(nf, {-1, -1, -1});
  for (int e = 0; e < ne; ++e)
    for (int f : d.edge_faces[e]) {
      if (f < 0) continue;
      const Tri& t = l.faces[f];
      for (int i = 0; i < 3; ++i) {
        const int a = t[i], b = t[(i + 1) % 3];
        if ((a == d.edges[e][0] && b == d.edges[e][1]) || (a == d.edges[e][1] && b == d.edges[e][0])) face_edge[f][i] = e;
      }
    }
  std::vector<int> order;
  order.reserve(ne);
  std::vector<std::uint8_t> ranked(ne, 0), visited(nf, 0);
  // Entry: the face in which the seed runs from `from` to `to` (on a boundary edge, its only face).
  int from = d.edges[seed][0], to = d.edges[seed][1];
  if (reversed) std::swap(from, to);
  int f0 = -1, k0 = 0;
  for (int pass = 0; pass < 2 && f0 < 0; ++pass)
    for (int f : d.edge_faces[seed]) {
      if (f < 0 || f0 >= 0) continue;
      const Tri& t = l.faces[f];
      for (int i = 0; i < 3; ++i)
        if (t[i] == from && t[(i + 1) % 3] == to) f0 = f, k0 = i;
      if (pass == 1 && f0 < 0)  // boundary edge oriented the other way: enter its face anyway
        for (int i = 0; i < 3; ++i)
          if (face_edge[f][i] == seed) f0 = f, k0 = i;
    }
  std::vector<std::pair<int, int>> queue{{f0, k0}};
  visited[f0] = 1;
  for (size_t q = 0; q < queue.size(); ++q) {
    const auto [f, k] = queue[q];
    for (int i = 0; i < 3; ++i) {
      const int e = face_edge[f][(k + i) % 3];
      if (e >= 0 && !ranked[e]) ranked[e] = 1, order.push_back(e);
    }
    for (int i = 0; i < 3; ++i) {
      const int c = (k + i) % 3;
      const int e = face_edge[f][c];
      if (e < 0) continue;
      const int g = d.edge_faces[e][0] == f ? d.edge_faces[e][1] : d.edge_faces[e][0];
      if (g < 0 || visited[g]) continue;
      visited[g] = 1;
      // Enter g through the shared edge, walked in g's orientation (the reverse of f's).
      const int a = l.faces[f][(c + 1) % 3], b = l.faces[f][c];
      int kg = 0;
      for (int j = 0; j < 3; ++j)
        if (l.faces[g][j] == a && l.faces[g][(j + 1) % 3] == b) kg = j;
      queue.push_back({g, kg});
    }
  }
  if (static_cast<int>(order.size()) < ne)
    for (int e : edges_by_length(h, level))
      if (!ranked[e]) order.push_back(e);
  return order;
}

bool canonical_seed_reversed(const Hierarchy& h, int level, int seed) {
  const Level& l = h.levels[level];
  const DetailLevel& d = h.details[level];
  const int a = d.edges[seed][0], b = d.edges[seed][1];
  double la = 0, lb = 0;
  for (const auto& e : d.edges) {
    const double len = norm(l.points[e[1]] - l.points[e[0]]);
    if (e[0] == a || e[1] == a) la += len;
    if (e[0] == b || e[1] == b) lb += len;
  }
  if (la != lb) return lb > la;
  const Vec3 pa = l.points[a], pb = l.points[b];
  return std::tie(pb.x, pb.y, pb.z) > std::tie(pa.x, pa.y, pa.z);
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
    n += face_normal(l.points, t);
  }
  n = n - u * dot(n, u);
  if (norm2(n) > 0) return normalized(n);
  // Degenerate neighbourhood: the coordinate axis least aligned with the edge, made perpendicular.
  Vec3 axis{1, 0, 0};
  if (std::abs(u.y) < std::abs(u.x)) axis = {0, 1, 0};
  if (std::abs(u.z) < std::abs(axis.x * u.x + axis.y * u.y)) axis = {0, 0, 1};
  return normalized(axis - u * dot(axis, u));
}

const std::vector<int>& TraversalCache::get(const Hierarchy& h, int level, int seed, bool reversed) {
  const auto key = std::make_tuple(level, seed, reversed);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = orders_.find(key);
    if (it != orders_.end()) return it->second;
  }
  std::vector<int> order = edges_by_traversal(h, level, seed, reversed);  // outside the lock
  std::lock_guard<std::mutex> lock(mutex_);
  return orders_.try_emplace(key, std::move(order)).first->second;  // map nodes never move
}

}  // namespace hwm
