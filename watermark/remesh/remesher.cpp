#include "remesh/remesher.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <optional>
#include <unordered_map>

#include "attacks/subdivision.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "core/topology.h"
#include "metrics/closest_point.h"
#include "metrics/hausdorff.h"
#include "remesh/maps.h"

namespace hwm {

namespace {

Vec3 face_normal(const Mesh& m, const Tri& t) {
  return cross(m.points[t[1]] - m.points[t[0]], m.points[t[2]] - m.points[t[0]]);
}

// Where each remesh vertex lies on the input: a face and its barycentric weights.
struct OnInput {
  int face = -1;
  std::array<double, 3> w{1, 0, 0};
};

// The sine of a triangle's smallest angle (the one opposite its shortest edge): twice its area over the
// product of its two longer edges; 0 without area.
double min_angle_sine(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double l[3] = {norm(b - c), norm(c - a), norm(a - b)};
  const double others = l[0] * l[1] * l[2] / std::max(std::min({l[0], l[1], l[2]}), 1e-300);
  return others > 0 ? norm(cross(b - a, c - a)) / others : 0.0;
}

constexpr double kSliver = 1e-3;       // a triangle's height over its longest edge below this: a sliver
constexpr double kFeatureCos = 0.7071;  // neighbouring input normals further apart than 45 degrees: a feature

// Moves remesh vertices over the input surface: a vertex goes to the closest point of its target among the
// input faces within a few face rings of where it lies, a walk on the surface that cannot jump across a
// thin part the way a closest-point projection can. `input_topology` is the input's (its opposite
// half-edges give the faces across each edge).
class SurfaceMover {
 public:
  SurfaceMover(Mesh& m, std::vector<OnInput>& where, const Mesh& input, const Topology& input_topology,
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
  // Where a vertex may go: anywhere on the surface, along the input's feature lines (a crease or, for a
  // vertex on the remesh's boundary, the input's boundary), or nowhere (a corner of the feature lines).
  enum class Kind : std::uint8_t { kFree, kCrease, kCorner };
  Kind kind(int v) const { return kind_[v]; }
  void set_kind(int v, Kind k) { kind_[v] = k; }
  const Topology::Rings& rings() const { return rings_; }
  const Vec3& input_normal(int v) const { return normal_[where_[v].face]; }
  // A triangle turned over: its normal opposes the input's under its corners, or the normal of the input
  // face nearest to its centroid (the report's test, which also catches a triangle spanning a thin crest).
  bool folded(int f) const { return !(agreement(m_.faces[f]) > 0); }
  bool folded(const Tri& t) const { return !(agreement(t) > 0); }
  // The smaller cosine between the triangle's normal and those two references; -1 for a sliver (height
  // under kSliver of the longest edge), whose normal says nothing.
  double agreement(const Tri& t) const {
    const Vec3 &a = m_.points[t[0]], &b = m_.points[t[1]], &c = m_.points[t[2]];
    const double longest2 = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
    if (!(norm(cross(b - a, c - a)) > kSliver * longest2)) return -1;
    const Vec3 ref = normalized(normal_[where_[t[0]].face] + normal_[where_[t[1]].face] + normal_[where_[t[2]].face]);
    const Vec3 n = normalized(cross(b - a, c - a));
    const ClosestHit h = index_.closest_from((m_.points[t[0]] + m_.points[t[1]] + m_.points[t[2]]) / 3.0, where_[t[0]].face);
    return std::min(dot(n, ref), dot(n, normal_[h.face]));
  }
  // The mean of v's neighbours, moved `step` of the way and kept in the input's tangent plane under v; for a
  // vertex on a feature line, the mean of its neighbours on feature lines (it then slides along its line).
  Vec3 relaxed(int v, double step) const {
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
  // Moves v to the closest point of `target` among the input faces within a few face rings of where it lies
  // (for a vertex on a feature line, among those faces' feature edges; a corner stays).
  // A move is taken back when it would turn more of v's triangles against the input's normals under their
  // corners, or, turning as many, leave the smallest angle around v below the floor (when it was above it;
  // below, when smaller than it was): no step of the remesher creates a folded or degenerate triangle, and
  // one that unfolds a triangle is taken even if the angles then need raising.
  void move(int v, const Vec3& target) {
    if (kind_[v] == Kind::kCorner || v < frozen_) return;
    const auto before = state(v);
    const StarQuality q0 = star_quality(v);
    search(v, target);
    const StarQuality q1 = star_quality(v);
    if (q1.turned > q0.turned || (q1.turned == q0.turned && q1.min_sine < std::min(sin_floor_, q0.min_sine)))
      restore(v, before);
  }
  // The smallest sine of a triangle's smallest angle around v, over those that face the input's normals
  // under their corners, and how many do not.
  struct StarQuality {
    double min_sine = 1;
    int turned = 0;
  };
  // Over v's triangles at every level it belongs to (the output's, then the coarser levels').
  StarQuality star_quality(int v) const {
    StarQuality q;
    around(v, [&](const Tri& t) {
      const Vec3 &a = m_.points[t[0]], &b = m_.points[t[1]], &c = m_.points[t[2]];
      const Vec3 ref = normal_[where_[t[0]].face] + normal_[where_[t[1]].face] + normal_[where_[t[2]].face];
      if (strict_ ? !(agreement(t) > 0) : !(dot(cross(b - a, c - a), ref) > 0)) ++q.turned;  // a folded triangle's angles say nothing
      else q.min_sine = std::min(q.min_sine, min_angle_sine(a, b, c));
    });
    return q;
  }
  // The folded triangles around v at every level it belongs to, then how far the worst of them is turned.
  double folds_around(int v) const {
    double n = 0, worst = 1;
    around(v, [&](const Tri& t) {
      const double a = agreement(t);
      if (!(a > 0)) n += 1;
      worst = std::min(worst, std::isfinite(a) ? a : -1.0);
    });
    return 4 * n + (1 - worst);
  }
  // Calls fn(triangle) for v's triangles in the output and in every coarser level that holds v.
  template <class Fn>
  void around(int v, Fn&& fn) const {
    for (int k = outgoing_.offset[v]; k < outgoing_.offset[v + 1]; ++k) fn(m_.faces[Topology::face_of(outgoing_.halfedge[k])]);
    for (const Level& l : coarse_)
      if (v < l.vertices)
        for (int k = l.out.offset[v]; k < l.out.offset[v + 1]; ++k) fn(l.faces[Topology::face_of(l.out.halfedge[k])]);
  }
  // Every triangle of every level, the output's first.
  template <class Fn>
  void each_triangle(Fn&& fn) const {
    for (const Tri& t : m_.faces) fn(t);
    for (const Level& l : coarse_)
      for (const Tri& t : l.faces) fn(t);
  }
  // The coarser levels of the output's hierarchy, kept as good as the output: `base` refined 0 .. levels - 1
  // times (subdivide() numbers the coarser vertices first, so their points are the output's first ones).
  void set_coarse_levels(const Mesh& base, int levels) {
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
  void set_angle_floor(double degrees) { sin_floor_ = std::sin(degrees * std::numbers::pi / 180); }
  // Strict: a triangle counts as turned by the full test of folded() (which also asks the input face nearest
  // to its centroid, a search per triangle), for the few moves of the angle and fold repairs.
  void set_strict(bool on) { strict_ = on; }
  // Frozen: the base's vertices (the first ones) stay where they are. They do during the relaxation, coverage
  // and untangling, whose cheap test of a fold would not see one at level 0, and move only in the angle and
  // fold repairs, which check every level with the full test: level 0 starts as the base the decimation kept
  // free of folds and needles.
  void set_base_frozen(bool on) { frozen_ = on ? base_vertices_ : 0; }

 private:
  void search(int v, const Vec3& target) {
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
 public:
  // A vertex on a crease or a tip: the input normals under it and under a neighbour differ by more than
  // 45 degrees. Relaxation leaves it where the map put it, on the feature.
  bool on_feature(int v) const {
    const Vec3& n = input_normal(v);
    for (int k = rings_.offset[v]; k < rings_.offset[v + 1]; ++k)
      if (dot(n, input_normal(rings_.vertex[k])) < kFeatureCos) return true;
    return false;
  }
  // A vertex's position and place on the input, to try a move and take it back.
  std::pair<Vec3, OnInput> state(int v) const { return {m_.points[v], where_[v]}; }
  void restore(int v, const std::pair<Vec3, OnInput>& s) { m_.points[v] = s.first, where_[v] = s.second; }
  double mean_edge(int v) const {
    const int b = rings_.offset[v], e = rings_.offset[v + 1];
    double s = 0;
    for (int k = b; k < e; ++k) s += norm(m_.points[rings_.vertex[k]] - m_.points[v]);
    return s / std::max(1, e - b);
  }

 private:
  // Input feature edges: the boundary, and edges whose two faces' normals are more than kCreaseDeg apart.
  // A remesh vertex lying on one (the map puts the vertices of base edges that follow a crease onto it) is a
  // crease vertex; one on an input vertex where the feature lines end or meet (not exactly two feature
  // edges) is a corner; a remesh boundary vertex is always on the boundary line.
  void classify_features() {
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
  static constexpr double kCreaseDeg = 40;
  double sin_floor_ = 0;
  bool strict_ = false;
  struct Level {
    std::vector<Tri> faces;
    Topology::Outgoing out;
    int vertices = 0;
  };
  std::vector<Level> coarse_;
  int base_vertices_ = 0, frozen_ = 0;  // vertices below frozen_ do not move

  Mesh& m_;
  std::vector<OnInput>& where_;
  const Mesh& input_;
  const TriangleBvh& index_;
  Topology::Rings rings_;
  Topology::Outgoing outgoing_;
  std::vector<std::array<int, 3>> across_;
  std::vector<std::array<bool, 3>> feature_edge_;
  std::vector<Kind> kind_;
  std::vector<Vec3> normal_;
  std::vector<int> seen_, frontier_, next_;
};

// Greedy repair of the folds that relaxation leaves: each vertex of a folded triangle tries a few moves
// along the surface (towards its neighbours' mean by a quarter, a half and all the way, and half way to
// each neighbour) and keeps the one that leaves the fewest folded triangles around it, if that is fewer
// than now. Returns the folded triangles left.
int repair_folds(SurfaceMover& mover, Mesh& m, int rounds) {
  const int nv = m.num_vertices();
  const Topology::Rings& rings = mover.rings();
  int left = 0, before = -1, stuck = 0;
  for (int round = 0; round <= rounds; ++round) {
    std::vector<int> todo;
    std::vector<std::uint8_t> queued(nv, 0);
    left = 0;
    mover.each_triangle([&](const Tri& t) {
      if (!mover.folded(t)) return;
      ++left;
      for (int v : t)
        if (!queued[v]) queued[v] = 1, todo.push_back(v);
    });
    if (left == 0 || round == rounds) break;
    // When a round clears nothing, the fold's neighbours move too (one ring more each such round): a fold
    // wedged between them cannot open by moving its own corners alone.
    stuck = left < before || before < 0 ? 0 : stuck + 1;
    before = left;
    for (int grow = 0; grow < std::min(stuck, 3); ++grow) {
      const size_t n = todo.size();
      for (size_t i = 0; i < n; ++i)
        for (int k = rings.offset[todo[i]]; k < rings.offset[todo[i] + 1]; ++k)
          if (!queued[rings.vertex[k]]) queued[rings.vertex[k]] = 1, todo.push_back(rings.vertex[k]);
    }
    for (int v : todo) {
      if (mover.kind(v) == SurfaceMover::Kind::kCorner || rings.boundary[v]) continue;
      // A vertex on a crease tries moves along it and, as well, off it: the best is kept, and a vertex taken
      // off its line stays free (a short run of sharp edges at a tip is no crease to keep, and a fold costs
      // more than a cut corner).
      const bool crease = mover.kind(v) == SurfaceMover::Kind::kCrease;
      const auto start = mover.state(v);
      double best = mover.folds_around(v);
      std::optional<std::pair<Vec3, OnInput>> chosen;
      bool chosen_free = false;
      std::vector<Vec3> targets;
      for (double t : {0.25, 0.5, 1.0}) targets.push_back(mover.relaxed(v, t));
      for (int k = rings.offset[v]; k < rings.offset[v + 1]; ++k)
        for (double t : {0.25, 0.5, 0.9}) {
          Vec3 d = (m.points[rings.vertex[k]] - start.first) * t;
          const Vec3& n = mover.input_normal(v);
          targets.push_back(start.first + d - n * dot(d, n));
        }
      for (const bool free : {false, true}) {
        if (free && !crease) break;
        if (free) mover.set_kind(v, SurfaceMover::Kind::kFree);
        for (const Vec3& target : targets) {
          mover.move(v, target);
          const double c = mover.folds_around(v);
          if (c < best) best = c, chosen = mover.state(v), chosen_free = free;
          mover.restore(v, start);
        }
        if (free) mover.set_kind(v, SurfaceMover::Kind::kCrease);
      }
      if (chosen) {
        mover.restore(v, *chosen);
        if (chosen_free) mover.set_kind(v, SurfaceMover::Kind::kFree);
      }
    }
  }
  return left;
}

// Triangles whose smallest angle is below the floor: each corner of one tries a few moves along the surface
// (towards its neighbours' mean by a quarter, a half and all the way; away from the opposite edge's line by
// a half and all of its distance to it; away from either other corner, for a needle) and keeps the one that leaves the largest smallest angle around it,
// if larger than now (the mover never lets a move fold a triangle). Returns the triangles left below it.
int improve_angles(SurfaceMover& mover, Mesh& m, double floor_deg, int rounds) {
  const double sin_floor = std::sin(floor_deg * std::numbers::pi / 180);
  auto min_sine = [&](const Tri& t) { return min_angle_sine(m.points[t[0]], m.points[t[1]], m.points[t[2]]); };
  int left = 0;
  for (int round = 0; round <= rounds; ++round) {
    std::vector<Tri> bad;
    mover.each_triangle([&](const Tri& t) {
      if (min_sine(t) < sin_floor) bad.push_back(t);
    });
    left = static_cast<int>(bad.size());
    if (left == 0 || round == rounds) break;
    for (const Tri& f : bad)
      for (int k = 0; k < 3; ++k) {
        const int v = f[k];
        // A corner of the feature lines tries free moves (a run of sharp edges ending at a tip is where
        // corners are most often wrongly seen); it stays a corner unless one of them is taken.
        const bool corner = mover.kind(v) == SurfaceMover::Kind::kCorner;
        if (corner && mover.rings().boundary[v]) continue;
        if (corner) mover.set_kind(v, SurfaceMover::Kind::kFree);
        const auto start = mover.state(v);
        double best = mover.star_quality(v).min_sine;
        std::optional<std::pair<Vec3, OnInput>> chosen;
        std::vector<Vec3> targets;
        for (double t : {0.25, 0.5, 1.0}) targets.push_back(mover.relaxed(v, t));
        const Vec3 &p = start.first, &e0 = m.points[f[(k + 1) % 3]], &e1 = m.points[f[(k + 2) % 3]];
        const Vec3 e = e1 - e0;
        const Vec3 foot = e0 + e * (dot(p - e0, e) / std::max(norm2(e), 1e-300));
        Vec3 away = p - foot;
        const Vec3& n = mover.input_normal(v);
        away -= n * dot(away, n);
        if (norm2(away) < 1e-24 * norm2(e)) away = normalized(cross(n, e)) * (0.3 * norm(e));  // on the line: either side
        for (double t : {0.5, 1.0, -0.5, -1.0}) targets.push_back(p + away * t);
        // a needle (the short edge at v): away from either other corner, along the edge
        for (const Vec3* w : {&e0, &e1}) {
          Vec3 d = p - *w;
          d -= n * dot(d, n);
          for (double t : {0.5, 1.0, 2.0}) targets.push_back(p + d * t);
        }
        for (const Vec3& target : targets) {
          mover.move(v, target);
          const double q = mover.star_quality(v).min_sine;
          if (q > best) best = q, chosen = mover.state(v);
          mover.restore(v, start);
        }
        if (chosen) mover.restore(v, *chosen);
        else if (corner) mover.set_kind(v, SurfaceMover::Kind::kCorner);
      }
  }
  return left;
}

// Coverage: where the map from the base compresses a protrusion, no remesh vertex may land on it. Each input
// sample is owned by the closest remesh triangle that faces its normal; a sample within kCovered edge
// lengths of it is covered and pulls nothing (so creases and well-sampled parts stay as the map put them);
// every vertex moves towards the centroid of the uncovered samples it owns (by `weight`, at most half its
// mean edge length per round).
constexpr double kCovered = 0.15;

void cover(SurfaceMover& mover, Mesh& m, const std::vector<Vec3>& samples, const std::vector<Vec3>& normals, int rounds,
           double weight) {
  const int nv = m.num_vertices();
  for (int round = 0; round < rounds; ++round) {
    const TriangleBvh index(m, SpatialIndex::kGrid);
    auto mean_edge = [&](const Tri& t) {
      return (norm(m.points[t[1]] - m.points[t[0]]) + norm(m.points[t[2]] - m.points[t[1]]) + norm(m.points[t[0]] - m.points[t[2]])) / 3;
    };
    // First the plain closest point (the grid, each answer the hint for the next sample): a sample that
    // close to the remesh is covered. Only the others look for the closest triangle facing their normal.
    std::vector<ClosestHit> hits(samples.size());
    constexpr size_t kChunk = 2048;
    tbb::parallel_for(size_t{0}, (samples.size() + kChunk - 1) / kChunk, [&](size_t c) {
      int hint = -1;
      for (size_t i = c * kChunk; i < std::min(samples.size(), (c + 1) * kChunk); ++i) {
        const ClosestHit near = index.closest_from(samples[i], hint);
        hint = near.face;
        const double e = kCovered * mean_edge(m.faces[near.face]);
        if (near.distance2 < e * e) {
          hits[i].face = -1;
          continue;
        }
        hits[i] = index.closest_facing(samples[i], normals[i]);
        if (hits[i].face < 0) hits[i] = near;
        const double ef = kCovered * mean_edge(m.faces[hits[i].face]);
        if (hits[i].distance2 < ef * ef) hits[i].face = -1;
      }
    });
    std::vector<Vec3> acc(nv);
    std::vector<double> wsum(nv, 0.0);
    for (size_t i = 0; i < samples.size(); ++i) {
      if (hits[i].face < 0) continue;  // covered
      const Tri& t = m.faces[hits[i].face];
      const auto w = barycentric(hits[i].point, m.points[t[0]], m.points[t[1]], m.points[t[2]]);
      for (int k = 0; k < 3; ++k) {
        const double wk = std::clamp(w[k], 0.0, 1.0);
        acc[t[k]] += samples[i] * wk;
        wsum[t[k]] += wk;
      }
    }
    for (int v = 0; v < nv; ++v) {
      if (!(wsum[v] > 0)) continue;
      Vec3 pull = (acc[v] / wsum[v] - m.points[v]) * weight;
      const double len = norm(pull), cap = 0.5 * mover.mean_edge(v);
      if (len > cap) pull = pull * (cap / len);
      mover.move(v, m.points[v] + pull);
    }
  }
}

// Local relaxation where the map folds: where it stretches strongly, three neighbouring vertices can land
// on the input in the wrong turning order. Each round moves the vertices of the folded triangles and of
// their one-rings to their neighbours' mean along the surface. Returns the folded triangles left.
int untangle(SurfaceMover& mover, Mesh& m, int rounds, double step) {
  const int nv = m.num_vertices();
  const Topology::Rings& rings = mover.rings();
  std::vector<std::uint8_t> active(nv, 0);
  int left = 0;
  for (int round = 0; round <= rounds; ++round) {
    std::fill(active.begin(), active.end(), 0);
    left = 0;
    for (int f = 0; f < m.num_faces(); ++f) {
      if (!mover.folded(f)) continue;
      ++left;
      for (int v : m.faces[f]) {
        active[v] = 1;
        for (int k = rings.offset[v]; k < rings.offset[v + 1]; ++k) active[rings.vertex[k]] = 1;
      }
    }
    if (left == 0 || round == rounds) break;
    for (int v = 0; v < nv; ++v)
      if (active[v]) mover.move(v, mover.relaxed(v, step));
  }
  return left;
}

// Faces whose normal opposes the normal of the input face nearest to their centroid.
std::vector<int> flipped_faces(const Mesh& m, const Mesh& reference, const TriangleBvh& ref) {
  std::vector<int> out;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Tri& t = m.faces[f];
    const Vec3 c = (m.points[t[0]] + m.points[t[1]] + m.points[t[2]]) / 3.0;
    const ClosestHit h = ref.closest(c);
    if (dot(face_normal(m, t), face_normal(reference, reference.faces[h.face])) < 0) out.push_back(f);
  }
  return out;
}

}  // namespace

namespace {

// A triangle's smallest angle in degrees and its aspect ratio (circumradius / (2 inradius), 1 for
// equilateral, infinite without area).
std::pair<double, double> triangle_quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = norm(b - c), lb = norm(c - a), lc = norm(a - b);
  const double area = 0.5 * norm(cross(b - a, c - a));
  auto angle = [](const Vec3& u, const Vec3& v) { return std::atan2(norm(cross(u, v)), dot(u, v)) * 180 / std::numbers::pi; };
  const double m0 = std::min({angle(b - a, c - a), angle(a - b, c - b), angle(a - c, b - c)});
  const double s = 0.5 * (la + lb + lc);
  const double aspect = area > 0 ? (la * lb * lc / (4 * area)) / (2 * area / s) : INFINITY;
  return {m0, aspect};
}

std::string percent(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g%%", x * 100);
  return b;
}

}  // namespace

void remesh_quality(const Mesh& m, const Mesh& reference, RemeshReport& r) {
  double min_angle = 180, sum_min = 0, max_aspect = 0, sum_aspect = 0;
  for (const Tri& t : m.faces) {
    const auto [m0, aspect] = triangle_quality(m.points[t[0]], m.points[t[1]], m.points[t[2]]);
    min_angle = std::min(min_angle, m0);
    sum_min += m0;
    max_aspect = std::max(max_aspect, aspect);
    sum_aspect += std::isfinite(aspect) ? aspect : 0;
  }
  const double nf = std::max<size_t>(1, m.faces.size());
  r.min_angle_deg = min_angle;
  r.mean_min_angle_deg = sum_min / nf;
  r.max_aspect = max_aspect;
  r.mean_aspect = sum_aspect / nf;
  const TriangleBvh ref(reference);
  r.flipped = static_cast<int>(flipped_faces(m, reference, ref).size());
  const MeshDistance d = mesh_distance(reference, m);
  const double diag = bounding_box(reference.points).diagonal();
  r.hd = d.hd, r.rms = d.mrms, r.hd_relative = d.hd / diag, r.rms_relative = d.mrms / diag;
}

std::vector<std::string> missed_targets(const RemeshReport& r, const RemeshOptions& o) {
  std::vector<std::string> out;
  if (!(r.hd_relative <= o.max_hd)) out.push_back("HD " + percent(r.hd_relative) + " > " + percent(o.max_hd));
  if (!(r.rms_relative <= o.max_rms)) out.push_back("RMS " + percent(r.rms_relative) + " > " + percent(o.max_rms));
  if (r.flipped > o.max_flipped) out.push_back(std::to_string(r.flipped) + " flipped triangles > " + std::to_string(o.max_flipped));
  if (!(r.min_angle_deg >= o.min_angle_deg)) {
    char b[96];
    std::snprintf(b, sizeof b, "min angle %.3g deg < %.3g deg", r.min_angle_deg, o.min_angle_deg);
    out.push_back(b);
  }
  // The coarser levels carry the robust mark: the same floor and no fold there either.
  for (const LevelQuality& q : r.level_quality) {
    if (q.level == r.levels) continue;
    char b[128];
    if (q.flipped > o.max_flipped) {
      std::snprintf(b, sizeof b, "%d flipped triangles at level %d > %d", q.flipped, q.level, o.max_flipped);
      out.push_back(b);
    }
    if (!(q.min_angle_deg >= o.min_angle_deg)) {
      std::snprintf(b, sizeof b, "min angle %.3g deg at level %d < %.3g deg", q.min_angle_deg, q.level, o.min_angle_deg);
      out.push_back(b);
    }
  }
  return out;
}

void check_remesh_options(const RemeshOptions& o) {
  if (o.levels < 1 || o.levels > 8) throw InvalidParameter("--levels must be between 1 and 8");
  if (o.base_vertices < 4) throw InvalidParameter("--base-vertices must be at least 4");
  if (o.passes < 0 || o.relax_rounds < 0 || o.coverage_rounds < 0 || o.iterations < 0 || o.repair_rounds < 0 ||
      o.angle_rounds < 0)
    throw InvalidParameter(
        "--passes, --relax-rounds, --coverage-rounds, --iterations, --repair-rounds and --angle-rounds must not be negative");
  if (!(o.min_angle_deg >= 0 && o.min_angle_deg <= 20)) throw InvalidParameter("--min-angle must be in [0, 20] degrees");
  if (!(o.max_hd > 0) || !(o.max_rms > 0) || o.max_flipped < 0)
    throw InvalidParameter("--max-hd and --max-rms must be positive, --max-flipped not negative");
  if (!(o.coverage >= 0 && o.coverage <= 1) || !(o.relaxation >= 0 && o.relaxation <= 1))
    throw InvalidParameter("--coverage and --relaxation must be in [0, 1]");
}

Mesh remesh(const Mesh& input, const RemeshOptions& o, RemeshReport* report, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  check_remesh_options(o);
  Topology topo;
  const TopologyIssue issue = topo.build(input.faces, input.num_vertices());
  if (issue.kind != TopologyIssue::kNone) throw MeshError("not a manifold triangle mesh: " + issue.describe());
  const int components = topo.count_components();
  if (components != 1)
    throw MeshError("the mesh has " + std::to_string(components) +
                    " connected components; the remesher takes one (split the file and remesh each part)");
  if (o.base_vertices >= input.num_vertices())
    throw ParameterError("--base-vertices " + std::to_string(o.base_vertices) + " is not below the input's " +
                         std::to_string(input.num_vertices()) + " vertices");
  const BaseParametrization domain(input, o.base_vertices, progress);
  const int base = domain.base().num_vertices();
  progress.update(0.3);
  // J levels of 1-to-4 refinement of the base; subdivide() lists the 4^J faces of base face f at
  // f 4^J .. (f + 1) 4^J - 1, so each vertex's weights in its base face come from its refined position.
  Mesh cur = subdivide(domain.base(), SubdivisionScheme::kMidpoint, o.levels);
  std::vector<SurfacePoint> on_input;
  {
    std::vector<SurfacePoint> on_base(cur.num_vertices());
    std::vector<std::uint8_t> done(cur.num_vertices(), 0);
    for (int f = 0; f < cur.num_faces(); ++f) {
      const Tri& bt = domain.base().faces[f >> (2 * o.levels)];
      const Mesh& b = domain.base();
      for (int v : cur.faces[f]) {
        if (done[v]) continue;
        done[v] = 1;
        on_base[v] = {bt, barycentric(cur.points[v], b.points[bt[0]], b.points[bt[1]], b.points[bt[2]])};
      }
    }
    cur.points = domain.to_input(on_base, &on_input);
  }
  progress.update(0.5);
  std::vector<std::vector<Vec3>> snapshots;
  {
    std::unordered_map<std::uint64_t, int> face_of;
    for (int f = 0; f < input.num_faces(); ++f) face_of[triangle_key(input.faces[f][0], input.faces[f][1], input.faces[f][2])] = f;
    std::vector<OnInput> where(cur.num_vertices());
    for (int v = 0; v < cur.num_vertices(); ++v) {
      const SurfacePoint& p = on_input[v];
      const int f = face_of.at(triangle_key(p.tri[0], p.tri[1], p.tri[2]));
      where[v] = {f, barycentric(cur.points[v], input.points[input.faces[f][0]], input.points[input.faces[f][1]],
                                 input.points[input.faces[f][2]])};
    }
    const TriangleBvh input_index(input, SpatialIndex::kGrid);
    SurfaceMover mover(cur, where, input, topo, input_index);
    mover.set_angle_floor(o.min_angle_deg);
    mover.set_coarse_levels(domain.base(), o.levels);
    mover.set_base_frozen(true);
    snapshots.push_back(cur.points);  // the map's own placement
    for (int pass = 0; pass < o.passes; ++pass) {
      // Relaxation of every vertex off the features, for evenly spread vertices (the map leaves them as
      // uneven as its stretch; the WCVs of an uneven mesh are mostly tangential, and an attacker's smoothing
      // moves exactly those). Coverage, untangling and repair then undo what it cost at tips and creases;
      // the last pass only does those.
      for (int r = 0; pass + 1 < o.passes && r < o.relax_rounds; ++r)
        for (int v = 0; v < cur.num_vertices(); ++v)
          if (mover.kind(v) != SurfaceMover::Kind::kFree || !mover.on_feature(v)) mover.move(v, mover.relaxed(v, o.relaxation));
      if (o.coverage > 0 && o.coverage_rounds > 0) {
        std::vector<Vec3> sample_normals;
        const std::vector<Vec3> samples =
            area_samples(input, 4LL * cur.num_vertices(), 0x72656d657368ULL + pass, &sample_normals);
        cover(mover, cur, samples, sample_normals, o.coverage_rounds, o.coverage);
      }
      untangle(mover, cur, o.iterations, o.relaxation);
      // The repair may need to pass a triangle below the floor to unfold another: it runs without the
      // floor, and the angles are raised again after it (the mover then never folds a triangle).
      mover.set_base_frozen(false);
      mover.set_strict(true);
      improve_angles(mover, cur, o.min_angle_deg, o.angle_rounds);
      mover.set_angle_floor(0);
      repair_folds(mover, cur, o.repair_rounds);
      mover.set_angle_floor(o.min_angle_deg);
      improve_angles(mover, cur, o.min_angle_deg, o.angle_rounds);
      mover.set_strict(false);
      mover.set_base_frozen(true);
      if (pass + 1 < o.passes) snapshots.push_back(cur.points);
      progress.update(0.5 + 0.45 * (pass + 1) / o.passes);
      progress.check();
    }
  }
  // The report of the output as it stands; when it misses a target, the states after the earlier passes and
  // the map's own placement are assessed too, latest first, and the one that misses least is returned (on a
  // piecewise flat input the map alone can be exact, and the passes only cost it).
  auto assess = [&](const Mesh& m) {
    RemeshReport r;
    r.base_vertices = base;
    r.levels = o.levels;
    r.vertices = m.num_vertices();
    r.faces = m.num_faces();
    remesh_quality(m, input, r);
    // Levels 0 .. J - 1: the base refined j times; subdivide() keeps the coarser vertices first.
    const TriangleBvh ref(input);
    Mesh level = domain.base();
    for (int j = 0; j <= o.levels; ++j) {
      if (j > 0) level = subdivide(level, SubdivisionScheme::kMidpoint, 1);
      LevelQuality q;
      q.level = j, q.vertices = level.num_vertices(), q.faces = level.num_faces();
      if (j == o.levels) {
        q.min_angle_deg = r.min_angle_deg, q.max_aspect = r.max_aspect, q.flipped = r.flipped;
      } else {
        Mesh at = level;
        std::copy(m.points.begin(), m.points.begin() + level.num_vertices(), at.points.begin());
        q.min_angle_deg = 180;
        for (const Tri& t : at.faces) {
          const auto [m0, aspect] = triangle_quality(at.points[t[0]], at.points[t[1]], at.points[t[2]]);
          q.min_angle_deg = std::min(q.min_angle_deg, m0), q.max_aspect = std::max(q.max_aspect, aspect);
        }
        q.flipped = static_cast<int>(flipped_faces(at, input, ref).size());
      }
      r.level_quality.push_back(q);
    }
    r.missed = missed_targets(r, o);
    return r;
  };
  RemeshReport best = assess(cur);
  for (auto it = snapshots.rbegin(); !best.targets_met() && it != snapshots.rend(); ++it) {
    progress.check();
    Mesh earlier = cur;
    earlier.points = std::move(*it);
    RemeshReport r = assess(earlier);
    if (r.missed.size() < best.missed.size()) best = std::move(r), cur = std::move(earlier);
  }
  if (report) {
    *report = std::move(best);
    report->ms = ms_since(t0);
  }
  progress.update(1.0);
  return cur;
}

Mesh remesh_auto(const Mesh& input, const RemeshOptions& o, const AutoBase& a, RemeshReport* report, Progress& progress) {
  if (!(a.growth > 1.05 && a.growth <= 4)) throw InvalidParameter("the base size growth must be in (1.05, 4]");
  if (!(a.budget_s > 0)) throw InvalidParameter("--budget must be a positive number of seconds");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<RemeshTry> tried;
  Mesh best;
  RemeshReport best_report;
  bool have = false;
  auto worse = [](const RemeshReport& x, const RemeshReport& y) {  // x misses more than y
    return x.missed.size() != y.missed.size() ? x.missed.size() > y.missed.size() : x.hd_relative > y.hd_relative;
  };
  RemeshOptions at = o;
  double last_s = 0;
  for (int k = 0;; ++k) {
    const double elapsed = ms_since(t0) / 1000;
    if (k > 0 && (at.base_vertices >= input.num_vertices() || elapsed + last_s * a.growth > a.budget_s)) break;
    // progress: the budget's share of each try, as far as it can be told
    progress.set_range(std::min(0.95, elapsed / a.budget_s), std::min(0.99, (elapsed + std::max(last_s * a.growth, 1.0)) / a.budget_s));
    RemeshReport r;
    Mesh m;
    try {
      m = remesh(input, at, &r, progress);
    } catch (...) {
      progress.set_range(0, 1);
      throw;
    }
    last_s = r.ms / 1000;
    tried.push_back({at.base_vertices, r.hd_relative, r.rms_relative, r.min_angle_deg, r.ms, r.flipped, r.targets_met()});
    if (!have || worse(best_report, r)) best = std::move(m), best_report = r, have = true;
    if (r.targets_met()) break;
    at.base_vertices = static_cast<int>(std::lround(at.base_vertices * a.growth));
  }
  progress.set_range(0, 1);
  progress.update(1.0);
  if (report) {
    *report = best_report;
    report->tried = std::move(tried);
    report->ms = ms_since(t0);
  }
  return best;
}

}  // namespace hwm
