#include "metrics/closest_point.h"

#include <algorithm>
#include <cmath>

namespace hwm {

Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

TriangleBvh::TriangleBvh(const Mesh& mesh) {
  const int n = mesh.num_faces();
  std::vector<Vec3> centroid(n);
  std::vector<int> order(n);
  for (int f = 0; f < n; ++f) {
    const Tri& t = mesh.faces[f];
    centroid[f] = (mesh.points[t[0]] + mesh.points[t[1]] + mesh.points[t[2]]) / 3.0;
    order[f] = f;
  }
  nodes_.reserve(2 * (n / 4 + 1));
  if (n == 0) return;
  nodes_.push_back({});
  build(0, 0, n, centroid, order);
  tri_.resize(3 * static_cast<size_t>(n));
  face_ = order;
  slot_.resize(n);
  for (int i = 0; i < n; ++i) slot_[order[i]] = i;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) tri_[3 * i + k] = mesh.points[mesh.faces[order[i]][k]];
  // Leaf boxes from the triangles themselves, inner boxes as unions (children come after their parent).
  for (int i = static_cast<int>(nodes_.size()) - 1; i >= 0; --i) {
    Node& nd = nodes_[i];
    for (int k = 0; k < 3; ++k) nd.lo[k] = INFINITY, nd.hi[k] = -INFINITY;
    auto grow = [&](const double* lo, const double* hi) {
      for (int k = 0; k < 3; ++k) nd.lo[k] = std::min(nd.lo[k], lo[k]), nd.hi[k] = std::max(nd.hi[k], hi[k]);
    };
    if (nd.count > 0) {
      for (int t = nd.first; t < nd.first + nd.count; ++t)
        for (int v = 0; v < 3; ++v) {
          const Vec3& p = tri_[3 * t + v];
          const double q[3] = {p.x, p.y, p.z};
          grow(q, q);
        }
    } else {
      grow(nodes_[i + 1].lo, nodes_[i + 1].hi);
      grow(nodes_[nd.first].lo, nodes_[nd.first].hi);
    }
  }
}

void TriangleBvh::build(int node, int begin, int end, std::vector<Vec3>& centroid, std::vector<int>& order) {
  if (end - begin <= 4) {
    nodes_[node].first = begin;
    nodes_[node].count = end - begin;
    return;
  }
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (int i = begin; i < end; ++i)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], centroid[order[i]][k]), hi[k] = std::max(hi[k], centroid[order[i]][k]);
  const Vec3 ext = hi - lo;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  const int mid = begin + (end - begin) / 2;
  // Ties broken by face index, so the tree does not depend on the standard library's nth_element.
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](int a, int b) {
    const double ca = centroid[a][axis], cb = centroid[b][axis];
    return ca < cb || (ca == cb && a < b);
  });
  nodes_[node].count = 0;
  const int left = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  build(left, begin, mid, centroid, order);
  const int right = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  nodes_[node].first = right;
  build(right, mid, end, centroid, order);
}

namespace {

inline double box_distance2(const double* lo, const double* hi, const Vec3& p) {
  double d = 0;
  for (int k = 0; k < 3; ++k) {
    const double v = p[k];
    const double e = v < lo[k] ? lo[k] - v : (v > hi[k] ? v - hi[k] : 0.0);
    d += e * e;
  }
  return d;
}

}  // namespace

ClosestHit TriangleBvh::closest(const Vec3& p, double bound2) const {
  ClosestHit best;
  best.distance2 = bound2;
  if (nodes_.empty()) return best;
  best = search(p, best, false);
  if (best.face < 0 && std::isfinite(bound2)) return closest(p, INFINITY);  // the bound was too small
  return best;
}

ClosestHit TriangleBvh::closest_from(const Vec3& p, int hint_face) const {
  if (hint_face < 0 || hint_face >= num_triangles()) return closest(p);
  const int t = slot_[hint_face];
  ClosestHit best;
  best.point = closest_on_triangle(p, tri_[3 * t], tri_[3 * t + 1], tri_[3 * t + 2]);
  best.distance2 = norm2(best.point - p);
  best.face = hint_face;
  return search(p, best, true);
}

ClosestHit TriangleBvh::closest_facing(const Vec3& p, const Vec3& normal) const {
  ClosestHit best;
  best.distance2 = INFINITY;
  if (nodes_.empty()) return best;
  return search(p, best, false, &normal);
}

ClosestHit TriangleBvh::search(const Vec3& p, ClosestHit best, bool found, const Vec3* facing) const {
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const int ni = stack[--top];
    const Node& nd = nodes_[ni];
    if (box_distance2(nd.lo, nd.hi, p) > best.distance2) continue;
    if (nd.count > 0) {
      for (int t = nd.first; t < nd.first + nd.count; ++t) {
        const Vec3 &a = tri_[3 * t], &b = tri_[3 * t + 1], &c = tri_[3 * t + 2];
        // The triangle's own box first: most triangles of a visited leaf are farther than the best so far.
        double lb = 0;
        for (int k = 0; k < 3; ++k) {
          const double lo = std::min({a[k], b[k], c[k]}), hi = std::max({a[k], b[k], c[k]}), v = p[k];
          const double e = v < lo ? lo - v : (v > hi ? v - hi : 0.0);
          lb += e * e;
        }
        if (lb > best.distance2) continue;
        if (facing && dot(cross(b - a, c - a), *facing) <= 0) continue;
        const Vec3 q = closest_on_triangle(p, tri_[3 * t], tri_[3 * t + 1], tri_[3 * t + 2]);
        const double d2 = norm2(q - p);
        // Equal distances keep the lower input face, so the reported face is order independent.
        if (d2 < best.distance2 || (d2 == best.distance2 && (!found || face_[t] < best.face))) {
          best.distance2 = d2;
          best.point = q;
          best.face = face_[t];
          found = true;
        }
      }
      continue;
    }
    const int l = ni + 1, r = nd.first;
    const double dl = box_distance2(nodes_[l].lo, nodes_[l].hi, p);
    const double dr = box_distance2(nodes_[r].lo, nodes_[r].hi, p);
    if (dl <= dr) {
      if (dr <= best.distance2) stack[top++] = r;
      if (dl <= best.distance2) stack[top++] = l;
    } else {
      if (dl <= best.distance2) stack[top++] = l;
      if (dr <= best.distance2) stack[top++] = r;
    }
  }
  return best;
}

}  // namespace hwm
