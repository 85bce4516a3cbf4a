#include "wavelet/lazy_wavelet.h"

#include <algorithm>
#include <cstring>
#include <cmath>
#include <numeric>
#include <optional>

#include "core/error.h"
#include "core/topology.h"

namespace hwm {

namespace {

bool bit_equal(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

// w + r, except that a +0.0 residual keeps w as it is (even -0.0) and a -0.0 residual flips the sign of
// a zero w (a signed zero that addition cannot produce).
double add_residual(double w, double r) {
  if (r != 0) return w + r;
  return std::signbit(r) && w == 0 ? -w : w;
}
double residual_of(double v, double w) {
  if (v == 0 && w == 0 && std::signbit(v) != std::signbit(w)) return -0.0;
  return v == w ? 0.0 : v - w;
}
Vec3 add_residual(const Vec3& w, const Vec3& r) {
  return {add_residual(w.x, r.x), add_residual(w.y, r.y), add_residual(w.z, r.z)};
}

enum Label : signed char { kUnknown = 0, kEven = 1, kOdd = 2 };

// Vertex valence that an odd vertex of a 1-to-4 split must have.
bool regular(const Topology::Rings& r, int v) {
  const int n = r.offset[v + 1] - r.offset[v];
  return r.boundary[v] ? n == 4 : n == 6;
}

struct Seed {
  int vertex = -1;
  int axis = -1;  // -1: the vertex is even; k: odd, with ring[k] and ring[k+3] (or both boundary ends) even
};

struct Attempt {
  bool ok = false;
  std::string reason;
  double energy = 0;  // sum of squared WCV norms, for the canonical choice
};

class Decomposer {
 public:
  Decomposer(const Level& fine, int level) : fine_(fine), level_(level) {}

  // Returns the coarse level and the details, or nothing with reason_ set.
  bool run(Level& coarse, DetailLevel& detail, Progress& progress) {
    const int nv = static_cast<int>(fine_.points.size());
    const int nf = static_cast<int>(fine_.faces.size());
    const TopologyIssue issue = topo_.build(fine_.faces, nv, false);
    if (issue.kind != TopologyIssue::kNone) return failure(issue.describe());
    rings_ = topo_.rings();
    progress.check();
    label_.assign(nv, kUnknown);
    ea_.assign(nv, -1);
    eb_.assign(nv, -1);
    component_.assign(nv, -1);
    // Connected components (by vertex), each labelled on its own.
    std::vector<std::vector<int>> comp_vertices;
    for (int s = 0; s < nv; ++s) {
      if (component_[s] >= 0) continue;
      const int c = static_cast<int>(comp_vertices.size());
      comp_vertices.emplace_back();
      auto& list = comp_vertices.back();
      component_[s] = c;
      list.push_back(s);
      for (size_t i = 0; i < list.size(); ++i) {
        const int v = list[i];
        for (int k = rings_.offset[v]; k < rings_.offset[v + 1]; ++k) {
          const int w = rings_.vertex[k];
          if (component_[w] < 0) {
            component_[w] = c;
            list.push_back(w);
          }
        }
      }
    }
    const int nc = static_cast<int>(comp_vertices.size());
    comp_face_offset_.assign(nc + 1, 0);
    for (int f = 0; f < nf; ++f) ++comp_face_offset_[component_[fine_.faces[f][0]] + 1];
    std::partial_sum(comp_face_offset_.begin(), comp_face_offset_.end(), comp_face_offset_.begin());
    comp_faces_.resize(nf);
    {
      std::vector<int> fill(comp_face_offset_.begin(), comp_face_offset_.end() - 1);
      for (int f = 0; f < nf; ++f) comp_faces_[fill[component_[fine_.faces[f][0]]]++] = f;
    }

    for (size_t c = 0; c < comp_vertices.size(); ++c) {
      if (!label_component(comp_vertices[c], static_cast<int>(c))) return false;
      progress.check();
    }
    build_coarse(coarse, detail);
    return reason_.empty();
  }

  const std::string& reason() const { return reason_; }

 private:
  bool failure(const std::string& why) {
    if (reason_.empty()) reason_ = "level " + std::to_string(level_ + 1) + ": " + why;
    return false;
  }

  bool label_component(const std::vector<int>& verts, int comp) {
    // An extraordinary vertex must be even: it pins the decomposition. Without one, every valid
    // decomposition gives the first vertex one of four roles; all are tried and the canonical one kept.
    std::vector<Seed> seeds;
    for (int v : verts) {
      if (!regular(rings_, v)) {
        if (seeds.empty() || v < seeds[0].vertex) seeds = {Seed{v, -1}};
      }
    }
    if (seeds.empty()) {
      const int p = *std::min_element(verts.begin(), verts.end());
      seeds.push_back({p, -1});
      const int axes = rings_.boundary[p] ? 1 : 3;
      for (int k = 0; k < axes; ++k) seeds.push_back({p, k});
    }
    std::optional<int> best;
    double best_energy = 0;
    std::vector<Vec3> best_evens;
    std::vector<signed char> best_label;
    std::vector<int> best_ea, best_eb;
    std::string first_reason;
    double second_gap = INFINITY;
    for (size_t s = 0; s < seeds.size(); ++s) {
      for (int v : verts) {
        label_[v] = kUnknown;
        ea_[v] = eb_[v] = -1;
      }
      const Attempt a = attempt(seeds[s], verts, comp, seeds.size() > 1);
      if (!a.ok) {
        if (first_reason.empty()) first_reason = a.reason;
        continue;
      }
      if (seeds.size() == 1) return true;
      std::vector<Vec3> evens;
      for (int v : verts)
        if (label_[v] == kEven) evens.push_back(fine_.points[v]);
      auto less = [](const Vec3& x, const Vec3& y) {
        return std::tie(x.x, x.y, x.z) < std::tie(y.x, y.y, y.z);
      };
      std::sort(evens.begin(), evens.end(), less);
      bool better = !best.has_value();
      if (!better) {
        const double tol = 1e-9 * std::max(best_energy, a.energy);
        if (a.energy < best_energy - tol) better = true;
        else if (std::abs(a.energy - best_energy) <= tol)
          better = std::lexicographical_compare(evens.begin(), evens.end(), best_evens.begin(), best_evens.end(), less);
      }
      if (best) {
        const double hi = std::max(best_energy, a.energy), lo = std::min(best_energy, a.energy);
        const double gap = hi > 0 ? (hi - lo) / hi : 0;
        if (better) second_gap = std::min(second_gap, gap);
        else second_gap = std::min(second_gap, gap);
      }
      if (better) {
        best = static_cast<int>(s);
        best_energy = a.energy;
        best_evens = std::move(evens);
        best_label.clear();
        best_ea.clear();
        best_eb.clear();
        for (int v : verts) {
          best_label.push_back(label_[v]);
          best_ea.push_back(ea_[v]);
          best_eb.push_back(eb_[v]);
        }
      }
    }
    if (!best) return failure(first_reason);
    choice_gap_ = std::min(choice_gap_, second_gap);
    for (size_t i = 0; i < verts.size(); ++i) {
      label_[verts[i]] = best_label[i];
      ea_[verts[i]] = best_ea[i];
      eb_[verts[i]] = best_eb[i];
    }
    return true;
  }

  // Position of `a` in v's ring, or -1.
  int ring_index(int v, int a) const {
    for (int k = rings_.offset[v]; k < rings_.offset[v + 1]; ++k)
      if (rings_.vertex[k] == a) return k - rings_.offset[v];
    return -1;
  }
  int ring_at(int v, int i) const { return rings_.vertex[rings_.offset[v] + i]; }

  // The even vertex across odd vertex m from even neighbour a, or -1 when m cannot be odd.
  int across(int m, int a, std::string& why) const {
    if (!regular(rings_, m)) {
      why = std::string(rings_.boundary[m] ? "boundary vertex " : "vertex ") + std::to_string(m) + " has valence " +
            std::to_string(rings_.offset[m + 1] - rings_.offset[m]) + "; as the odd neighbour of even vertex " +
            std::to_string(a) + " it would need valence " + (rings_.boundary[m] ? "4" : "6");
      return -1;
    }
    const int i = ring_index(m, a);
    if (rings_.boundary[m]) {
      if (i == 0) return ring_at(m, 3);
      if (i == 3) return ring_at(m, 0);
      why = "boundary vertex " + std::to_string(m) + " is odd but its even neighbour " + std::to_string(a) +
            " is not on the boundary";
      return -1;
    }
    return ring_at(m, (i + 3) % 6);
  }

  Attempt attempt(const Seed& seed, const std::vector<int>& verts, int comp, bool want_energy) {
    Attempt res;
    std::vector<int> queue;
    queue.reserve(verts.size() / 3 + 4);
    if (seed.axis < 0) {
      label_[seed.vertex] = kEven;
      queue.push_back(seed.vertex);
    } else {
      const int p = seed.vertex;
      const int x = ring_at(p, seed.axis);
      const int y = rings_.boundary[p] ? ring_at(p, 3) : ring_at(p, seed.axis + 3);
      label_[p] = kOdd;
      ea_[p] = x;
      eb_[p] = y;
      label_[x] = label_[y] = kEven;
      queue.push_back(x);
      queue.push_back(y);
    }
    std::string why;
    auto fail = [&](std::string w) {
      res.ok = false;
      res.reason = std::move(w);
      return res;
    };
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const int a = queue[qi];
      for (int k = rings_.offset[a]; k < rings_.offset[a + 1]; ++k) {
        const int m = rings_.vertex[k];
        if (label_[m] == kEven)
          return fail("vertices " + std::to_string(a) + " and " + std::to_string(m) +
                      " are adjacent but both would be even (no 1-to-4 split pattern)");
        if (label_[m] == kOdd) {
          if (ea_[m] != a && eb_[m] != a)
            return fail("vertex " + std::to_string(m) + " would be odd with more than two even neighbours (" +
                        std::to_string(ea_[m]) + ", " + std::to_string(eb_[m]) + ", " + std::to_string(a) + ")");
          continue;
        }
        const int b = across(m, a, why);
        if (b < 0) return fail(why);
        if (label_[b] == kOdd)
          return fail("vertex " + std::to_string(b) + " would have to be both odd and even");
        label_[m] = kOdd;
        ea_[m] = a;
        eb_[m] = b;
        if (label_[b] == kUnknown) {
          label_[b] = kEven;
          queue.push_back(b);
        }
      }
    }
    // Every vertex of a connected component is reached; check the faces form the split pattern.
    for (int k = comp_face_offset_[comp]; k < comp_face_offset_[comp + 1]; ++k) {
      const int f = comp_faces_[k];
      const Tri& t = fine_.faces[f];
      const int evens = (label_[t[0]] == kEven) + (label_[t[1]] == kEven) + (label_[t[2]] == kEven);
      if (evens > 1) return fail("face " + std::to_string(f) + " has two even vertices");
      if (evens == 1) {
        int r = 0;
        while (label_[t[r]] != kEven) ++r;
        const int e = t[r], m1 = t[(r + 1) % 3], m2 = t[(r + 2) % 3];
        const bool on1 = ea_[m1] == e || eb_[m1] == e, on2 = ea_[m2] == e || eb_[m2] == e;
        if (!on1 || !on2)
          return fail("face " + std::to_string(f) + " is not a corner of a split triangle at vertex " +
                      std::to_string(e));
      } else {
        for (int i = 0; i < 3; ++i)
          if (common(t[i], t[(i + 1) % 3]) < 0)
            return fail("face " + std::to_string(f) + " is not the middle triangle of a split triangle");
      }
    }
    res.ok = true;
    if (!want_energy) return res;
    for (int v : verts) {
      if (label_[v] != kOdd) continue;
      const Vec3 c = fine_.points[v] - midpoint(fine_.points[ea_[v]], fine_.points[eb_[v]]);
      res.energy += norm2(c);
    }
    return res;
  }

  // The even vertex shared by the coarse edges of odd vertices x and y (-1 if none or ambiguous).
  int common(int x, int y) const {
    const int xa = ea_[x], xb = eb_[x], ya = ea_[y], yb = eb_[y];
    const bool a = xa == ya || xa == yb, b = xb == ya || xb == yb;
    if (a == b) return -1;
    return a ? xa : xb;
  }

  void build_coarse(Level& coarse, DetailLevel& d) {
    const int nv = static_cast<int>(fine_.points.size());
    std::vector<int> coarse_index(nv, -1);
    for (int v = 0; v < nv; ++v) {
      if (label_[v] != kEven) continue;
      coarse_index[v] = static_cast<int>(d.even.size());
      d.even.push_back(v);
    }
    const int nc = static_cast<int>(d.even.size());
    coarse.points.resize(nc);
    for (int i = 0; i < nc; ++i) coarse.points[i] = fine_.points[d.even[i]];
    std::vector<int> edge_of(nv, -1);
    for (int v = 0; v < nv; ++v) {
      if (label_[v] != kOdd) continue;
      int a = coarse_index[ea_[v]], b = coarse_index[eb_[v]];
      if (a > b) std::swap(a, b);
      edge_of[v] = static_cast<int>(d.edges.size());
      d.edges.push_back({a, b});
      d.odd.push_back(v);
    }
    const int ne = static_cast<int>(d.edges.size());
    // Coarse edges must be distinct: group by first endpoint.
    {
      std::vector<int> off(nc + 1, 0);
      for (const auto& e : d.edges) ++off[e[0] + 1];
      std::partial_sum(off.begin(), off.end(), off.begin());
      std::vector<int> list(ne), fill(off.begin(), off.end() - 1);
      for (int e = 0; e < ne; ++e) list[fill[d.edges[e][0]]++] = e;
      for (int a = 0; a < nc; ++a)
        for (int i = off[a]; i < off[a + 1]; ++i)
          for (int k = i + 1; k < off[a + 1]; ++k)
            if (d.edges[list[i]][1] == d.edges[list[k]][1]) {
              failure("odd vertices " + std::to_string(d.odd[list[i]]) + " and " + std::to_string(d.odd[list[k]]) +
                      " would both split coarse edge (" + std::to_string(d.even[a]) + ", " +
                      std::to_string(d.even[d.edges[list[i]][1]]) + ")");
              return;
            }
    }
    d.edge_faces.assign(ne, {-1, -1});
    const int nf = static_cast<int>(fine_.faces.size());
    coarse.faces.reserve(nf / 4);
    for (int f = 0; f < nf; ++f) {
      const Tri& t = fine_.faces[f];
      if (label_[t[0]] != kOdd || label_[t[1]] != kOdd || label_[t[2]] != kOdd) continue;
      const int cf = static_cast<int>(coarse.faces.size());
      // Middle triangle (mAB, mBC, mCA) of coarse triangle (A, B, C), same orientation.
      coarse.faces.push_back({coarse_index[common(t[2], t[0])], coarse_index[common(t[0], t[1])],
                              coarse_index[common(t[1], t[2])]});
      for (int i = 0; i < 3; ++i) {
        auto& ef = d.edge_faces[edge_of[t[i]]];
        if (ef[0] < 0) ef[0] = cf;
        else if (ef[1] < 0) ef[1] = cf;
        else {
          failure("coarse edge split by vertex " + std::to_string(t[i]) + " would have more than two faces");
          return;
        }
      }
    }
    if (static_cast<int>(coarse.faces.size()) * 4 != nf) {
      failure(std::to_string(nf) + " faces but " + std::to_string(coarse.faces.size()) +
              " middle triangles: not every face belongs to a 1-to-4 split");
      return;
    }
    for (int e = 0; e < ne; ++e) {
      const int m = d.odd[e];
      const bool boundary = rings_.boundary[m];
      if ((d.edge_faces[e][1] >= 0) == boundary) {
        failure("vertex " + std::to_string(m) + " lies in the wrong number of middle triangles");
        return;
      }
    }
    // Two coarse faces sharing two edges are the same triangle twice (e.g. an octahedron seen as a
    // doubly covered triangle): not a valid coarser mesh.
    for (int cf = 0; cf < static_cast<int>(coarse.faces.size()); ++cf) {
      const Tri& t = coarse.faces[cf];
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        failure("coarse face from middle triangle near vertex " + std::to_string(d.even[t[0]]) + " is degenerate");
        return;
      }
    }
    // Two coarse faces sharing an edge and all three vertices are the same triangle twice.
    for (int e = 0; e < ne; ++e) {
      const auto& ef = d.edge_faces[e];
      if (ef[1] < 0) continue;
      const Tri &p = coarse.faces[ef[0]], &q = coarse.faces[ef[1]];
      int shared = 0;
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) shared += p[i] == q[k];
      if (shared == 3) {
        failure("coarse faces " + std::to_string(ef[0]) + " and " + std::to_string(ef[1]) +
                " would have the same three vertices (degenerate coarser mesh)");
        return;
      }
    }
    d.wcv.resize(ne);
    d.residual.resize(ne);
    for (int e = 0; e < ne; ++e) {
      const int m = d.odd[e];
      const Vec3 mid = midpoint(coarse.points[d.edges[e][0]], coarse.points[d.edges[e][1]]);
      const Vec3 v = fine_.points[m];
      const Vec3 c = v - mid;
      d.wcv[e] = c;
      const Vec3 w = mid + c;
      if (bit_equal(w, v)) continue;
      // v - w is exact here (w is within a few ulps of v); a -0.0 component marks a negative zero that
      // addition cannot produce.
      d.residual[e] = {residual_of(v.x, w.x), residual_of(v.y, w.y), residual_of(v.z, w.z)};
      ++residual_count_;
      if (!bit_equal(add_residual(w, d.residual[e]), v)) {
        failure("internal: odd vertex " + std::to_string(m) + " cannot be reconstructed bit for bit");
        return;
      }
    }
  }

 public:
  int residual_count_ = 0;
  double choice_gap_ = INFINITY;

 private:
  const Level& fine_;
  int level_;
  Topology topo_;
  Topology::Rings rings_;
  std::vector<signed char> label_;
  std::vector<int> ea_, eb_, component_;
  std::vector<int> comp_faces_, comp_face_offset_;
  std::string reason_;
};

}  // namespace

Hierarchy analyze(const Mesh& mesh, const AnalysisOptions& options, Progress& progress) {
  Hierarchy h;
  h.levels.push_back({mesh.points, mesh.faces});
  h.details.emplace_back();
  h.choice_gap.push_back(INFINITY);
  while (options.max_levels < 0 || h.num_levels() < options.max_levels) {
    Level coarse;
    DetailLevel detail;
    Decomposer dec(h.levels.back(), h.num_levels());
    if (!dec.run(coarse, detail, progress)) {
      h.stop_reason = dec.reason();
      break;
    }
    h.residual_count += dec.residual_count_;
    h.choice_gap.push_back(dec.choice_gap_);
    h.levels.push_back(std::move(coarse));
    h.details.push_back(std::move(detail));
  }
  if (h.stop_reason.empty()) h.stop_reason = "stopped at the requested maximum of " + std::to_string(options.max_levels) + " levels";
  return h;
}

Hierarchy analyze_semiregular(const Mesh& mesh, const std::string& name, int min_levels,
                              const AnalysisOptions& options, Progress& progress) {
  Hierarchy h = analyze(mesh, options, progress);
  if (h.num_levels() < min_levels) {
    if (h.num_levels() == 0) throw NotSemiregularError(name + ": not semiregular: " + h.stop_reason);
    throw NotSemiregularError(name + ": needs at least " + std::to_string(min_levels) +
                              " subdivision levels, has " + std::to_string(h.num_levels()) + " (" +
                              h.stop_reason + ")");
  }
  return h;
}

void Hierarchy::synthesize_step(int j) {
  const DetailLevel& d = details[j];
  const std::vector<Vec3>& cp = levels[j].points;
  std::vector<Vec3>& fp = levels[j - 1].points;
  const int nc = static_cast<int>(d.even.size());
  for (int i = 0; i < nc; ++i) fp[d.even[i]] = cp[i];
  const int ne = static_cast<int>(d.edges.size());
  for (int e = 0; e < ne; ++e) {
    const Vec3 w = midpoint(cp[d.edges[e][0]], cp[d.edges[e][1]]) + d.wcv[e];
    fp[d.odd[e]] = add_residual(w, d.residual[e]);
  }
}

void Hierarchy::synthesize(int from, int to) {
  for (int j = from; j > to; --j) synthesize_step(j);
}

Mesh Hierarchy::mesh(int level) const {
  Mesh m;
  m.points = levels[level].points;
  m.faces = levels[level].faces;
  return m;
}

}  // namespace hwm
