// The surface mover (remesh/surface_mover.h).
#include "remesh/surface_mover.h"

#include <algorithm>

#include "attacks/subdivision.h"

namespace hwm::remesh_detail {

double min_angle_sine(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double l[3] = {norm(b - c), norm(c - a), norm(a - b)};
  const double others = l[0] * l[1] * l[2] / std::max(std::min({l[0], l[1], l[2]}), 1e-300);
  return others > 0 ? norm(cross(b - a, c - a)) / others : 0.0;
}

SurfaceMover::SurfaceMover(Mesh& m, std::vector<OnInput>& where, const Mesh& input, const Topology& input_topology,
                           const TriangleBvh& index)
    : m_(m), where_(where), input_(input), index_(index) {
  Topology t;
  t.build(m.faces, m.num_vertices(), false);
  rings_ = t.rings();
  outgoing_ = t.outgoing();
  across_.assign(input.faces.size(), {-1, -1, -1});
  for (int f = 0; f < input.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int h = input_topology.opp(3 * f + k);
      if (h >= 0) across_[f][k] = Topology::face_of(h);
    }
  normal_.resize(input.faces.size());
  for (int f = 0; f < input.num_faces(); ++f) normal_[f] = normalized(face_normal(input, input.faces[f]));
  seen_.assign(input.faces.size(), -1);
  classify_features();
}

double SurfaceMover::agreement(const Tri& t) const {
  const Vec3 &a = m_.points[t[0]], &b = m_.points[t[1]], &c = m_.points[t[2]];
  const double longest2 = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
  if (!(norm(cross(b - a, c - a)) > kSliver * longest2)) return -1;
  const Vec3 ref = normalized(normal_[where_[t[0]].face] + normal_[where_[t[1]].face] + normal_[where_[t[2]].face]);
  const Vec3 n = normalized(cross(b - a, c - a));
  const ClosestHit h = index_.closest_from((m_.points[t[0]] + m_.points[t[1]] + m_.points[t[2]]) / 3.0, where_[t[0]].face);
  return std::min(dot(n, ref), dot(n, normal_[h.face]));
}

Vec3 SurfaceMover::relaxed(int v, double step) const {
  const int b = rings_.offset[v], e = rings_.offset[v + 1];
  Vec3 c;
  int n_used = 0;
  for (int k = b; k < e; ++k)
    if (kind_[v] == Kind::kFree || kind_[rings_.vertex[k]] != Kind::kFree) c += m_.points[rings_.vertex[k]], ++n_used;
  if (kind_[v] == Kind::kCorner || n_used < (kind_[v] == Kind::kFree ? 1 : 2)) return m_.points[v];
  Vec3 d = (c / static_cast<double>(n_used) - m_.points[v]) * step;
  const Vec3& n = input_normal(v);
  d -= n * dot(d, n);
  return m_.points[v] + d;
}

void SurfaceMover::move(int v, const Vec3& target) {
  if (kind_[v] == Kind::kCorner || v < frozen_) return;
  const auto before = state(v);
  const StarQuality q0 = star_quality(v);
  search(v, target);
  const StarQuality q1 = star_quality(v);
  if (q1.turned > q0.turned || (q1.turned == q0.turned && q1.min_sine < std::min(sin_floor_, q0.min_sine)))
    restore(v, before);
}

SurfaceMover::StarQuality SurfaceMover::star_quality(int v) const {
  StarQuality q;
  around(v, [&](const Tri& t) {
    const Vec3 &a = m_.points[t[0]], &b = m_.points[t[1]], &c = m_.points[t[2]];
    const Vec3 ref = normal_[where_[t[0]].face] + normal_[where_[t[1]].face] + normal_[where_[t[2]].face];
    if (strict_ ? !(agreement(t) > 0) : !(dot(cross(b - a, c - a), ref) > 0)) ++q.turned;  // a folded triangle's angles say nothing
    else q.min_sine = std::min(q.min_sine, min_angle_sine(a, b, c));
  });
  return q;
}

double SurfaceMover::folds_around(int v) const {
  double n = 0, worst = 1;
  around(v, [&](const Tri& t) {
    const double a = agreement(t);
    if (!(a > 0)) n += 1;
    worst = std::min(worst, std::isfinite(a) ? a : -1.0);
  });
  return 4 * n + (1 - worst);
}

void SurfaceMover::set_coarse_levels(const Mesh& base, int levels) {
  base_vertices_ = base.num_vertices();
  coarse_.clear();
  Mesh level = base;
  for (int j = 0; j < levels; ++j) {
    if (j > 0) level = subdivide(level, SubdivisionScheme::kMidpoint, 1);
    Level l;
    l.faces = level.faces;
    l.vertices = level.num_vertices();
    Topology t;
    t.build(l.faces, l.vertices, false);
    l.out = t.outgoing();
    coarse_.push_back(std::move(l));
  }
}

void SurfaceMover::search(int v, const Vec3& target) {
  const bool on_line = kind_[v] == Kind::kCrease;
  const bool boundary = rings_.boundary[v];
  constexpr int kDepth = 4;  // face rings searched around the vertex's face
  double best = INFINITY;
  const int start = where_[v].face;
  frontier_.assign(1, start);
  seen_[start] = v;
  for (int depth = 0; depth <= kDepth && !frontier_.empty(); ++depth) {
    next_.clear();
    for (int f : frontier_) {
      const Tri& it = input_.faces[f];
      const Vec3 &a = input_.points[it[0]], &b = input_.points[it[1]], &c = input_.points[it[2]];
      if (!on_line) {
        const Vec3 q = closest_on_triangle(target, a, b, c);
        const double d2 = norm2(q - target);
        if (d2 < best) best = d2, m_.points[v] = q, where_[v] = {f, barycentric(q, a, b, c)};
      } else {
        for (int k = 0; k < 3; ++k) {
          if (!(boundary ? across_[f][k] < 0 : feature_edge_[f][k])) continue;
          const Vec3 &p0 = input_.points[it[k]], &p1 = input_.points[it[(k + 1) % 3]];
          const Vec3 e = p1 - p0;
          const double t = std::clamp(dot(target - p0, e) / std::max(norm2(e), 1e-300), 0.0, 1.0);
          const Vec3 q = p0 + e * t;
          const double d2 = norm2(q - target);
          if (d2 < best) {
            best = d2, m_.points[v] = q;
            OnInput w{f, {0, 0, 0}};
            w.w[k] = 1 - t, w.w[(k + 1) % 3] = t;
            where_[v] = w;
          }
        }
      }
      if (depth < kDepth)
        for (int g : across_[f])
          if (g >= 0 && seen_[g] != v) seen_[g] = v, next_.push_back(g);
    }
    frontier_.swap(next_);
  }
}

bool SurfaceMover::on_feature(int v) const {
  const Vec3& n = input_normal(v);
  for (int k = rings_.offset[v]; k < rings_.offset[v + 1]; ++k)
    if (dot(n, input_normal(rings_.vertex[k])) < kFeatureCos) return true;
  return false;
}

double SurfaceMover::mean_edge(int v) const {
  const int b = rings_.offset[v], e = rings_.offset[v + 1];
  double s = 0;
  for (int k = b; k < e; ++k) s += norm(m_.points[rings_.vertex[k]] - m_.points[v]);
  return s / std::max(1, e - b);
}

void SurfaceMover::classify_features() {
  const double cos_crease = std::cos(kCreaseDeg * std::numbers::pi / 180);
  feature_edge_.assign(input_.faces.size(), {false, false, false});
  std::vector<int> degree(input_.points.size(), 0);
  for (int f = 0; f < input_.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int g = across_[f][k];
      if (g >= 0 && !(dot(normal_[f], normal_[g]) < cos_crease)) continue;
      feature_edge_[f][k] = true;
      if (g < 0 || f < g) ++degree[input_.faces[f][k]], ++degree[input_.faces[f][(k + 1) % 3]];
    }
  kind_.assign(m_.points.size(), Kind::kFree);
  constexpr double kOn = 1e-7;  // a barycentric weight this close to 0 or 1: on the edge or the vertex
  for (int v = 0; v < m_.num_vertices(); ++v) {
    const OnInput& w = where_[v];
    const Tri& t = input_.faces[w.face];
    bool corner = false, crease = rings_.boundary[v];
    for (int k = 0; k < 3; ++k) {
      if (w.w[k] > 1 - kOn && degree[t[k]] > 0 && degree[t[k]] != 2) corner = true;
      // edge k runs from corner k to corner k + 1; the point is on it when the third weight vanishes
      if (w.w[(k + 2) % 3] < kOn && feature_edge_[w.face][k]) crease = true;
    }
    kind_[v] = corner ? Kind::kCorner : crease ? Kind::kCrease : Kind::kFree;
  }
}

}  // namespace hwm::remesh_detail
