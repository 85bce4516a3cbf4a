// The repair passes (remesh/surface_repair.h).
#include "remesh/surface_repair.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace hwm::remesh_detail {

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
constexpr int kStalledAngleCount = 1000;

int improve_angles(SurfaceMover& mover, Mesh& m, double floor_deg, int rounds) {
  const double sin_floor = std::sin(floor_deg * std::numbers::pi / 180);
  auto min_sine = [&](const Tri& t) { return min_angle_sine(m.points[t[0]], m.points[t[1]], m.points[t[2]]); };
  int left = 0;
  for (int round = 0; round <= rounds; ++round) {
    std::vector<Tri> bad;
    mover.each_triangle([&](const Tri& t) {
      if (min_sine(t) < sin_floor) bad.push_back(t);
    });
    const int before = left;
    left = static_cast<int>(bad.size());
    if (left == 0 || round == rounds) break;
    // Thousands below the floor that a round barely thins (a CAD part whose map squeezes whole strips between
    // feature lines: 35,562 then 34,728 on an OpenSCAD example, a minute a round) are not the few needles
    // these moves are for; the rounds stop there, and the report names the miss.
    if (round > 0 && left >= kStalledAngleCount && left > 0.95 * before) break;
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

void cover_protrusions(SurfaceMover& mover, Mesh& m, const std::vector<Vec3>& samples, const std::vector<Vec3>& normals, int rounds,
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

}  // namespace hwm::remesh_detail
