// The analysis of the lazy wavelet (wavelet/lazy_wavelet.h): one decomposition step at a time (Decomposer: the
// faces typed by propagation, the canonical choice among hypotheses) and analyze() down to J levels. The
// Hierarchy's own operations are in hierarchy.cpp, the semiregular part of a mesh in semiregular_parts.cpp.
#include "wavelet/lazy_wavelet.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <map>
#include <cstring>
#include <cmath>
#include <numeric>

#include "core/components.h"
#include "core/error.h"
#include "core/topology.h"
#include "wavelet/residual.h"

namespace hwm {

using wavelet_detail::add_residual;
using wavelet_detail::residual_of;

namespace {

bool bit_equal(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

enum Label : signed char { kUnknown = 0, kEven = 1, kOdd = 2 };

// Role of a fine face in a 1-to-4 split: a corner, with the split triangle's (even) vertex at local
// index 0, 1 or 2, or the middle triangle of three odd vertices.
constexpr signed char kUntyped = -1, kMiddle = 3;

struct Hypothesis {
  int face = -1;
  signed char type = kUntyped;
};

struct Attempt {
  bool ok = false;
  std::string reason;
  double energy = 0;  // sum of squared WCV norms, for the canonical choice
};

// One decomposition step. The fine level comes with its opposite half-edges (half-edge 3 f + i runs from
// faces[f][i] to faces[f][(i + 1) % 3]; -1 on the boundary); the step returns the coarse level's in turn,
// so that only the input's connectivity is ever built from scratch. Faces are typed by propagation across
// edges (a middle triangle is surrounded by corners, a corner's side edges lead to corners at the same even
// vertex and its third edge to a middle triangle), which needs no vertex rings.
class Decomposer {
 public:
  Decomposer(const Level& fine, const std::vector<int>& opp, int level) : fine_(fine), opp_(opp), level_(level) {}

  // Fills the coarse level, the details and the coarse opposite half-edges, or returns false with reason() set.
  bool run(Level& coarse, DetailLevel& detail, std::vector<int>& coarse_opp, Progress& progress) {
    const int nv = static_cast<int>(fine_.points.size());
    const int nf = static_cast<int>(fine_.faces.size());
    const auto& faces = fine_.faces;
    face_count_.assign(nv, 0);
    boundary_.assign(nv, 0);
    for (int f = 0; f < nf; ++f) {
      const Tri& t = faces[f];
      for (int i = 0; i < 3; ++i) {
        ++face_count_[t[i]];
        if (opp_[3 * f + i] < 0) boundary_[t[i]] = boundary_[t[(i + 1) % 3]] = 1;
      }
    }
    type_.assign(nf, kUntyped);
    label_.assign(nv, kUnknown);
    ea_.assign(nv, -1);
    eb_.assign(nv, -1);
    // The extraordinary vertex of smallest index pins its component, which the typing search then covers
    // without a separate component search (the common case: one component with extraordinary vertices).
    int pin = 0;
    while (pin < nv && regular(pin)) ++pin;
    if (pin < nv) {
      int f = 0;
      while (f < nf && faces[f][0] != pin && faces[f][1] != pin && faces[f][2] != pin) ++f;
      if (f == nf) return failure("vertex " + std::to_string(pin) + " is in no face");
      const signed char corner = static_cast<signed char>(faces[f][0] == pin ? 0 : faces[f][1] == pin ? 1 : 2);
      const Attempt a = attempt({f, corner}, false);
      if (!a.ok) return failure(a.reason);
      progress.check();
    }
    // Remaining components, each found first (its faces are needed to pin it or to try four labellings),
    // unless the pinned one holds every face (queue_ is its faces).
    const bool all_typed = pin < nv && queue_.size() == static_cast<size_t>(nf);
    std::vector<unsigned char> reached(all_typed ? 0 : nf, 0);
    std::vector<int> comp;
    for (int f0 = 0; f0 < (all_typed ? 0 : nf); ++f0) {
      if (reached[f0] || type_[f0] != kUntyped) continue;
      comp.clear();
      comp.push_back(f0);
      reached[f0] = 1;
      for (size_t i = 0; i < comp.size(); ++i)
        for (int k = 0; k < 3; ++k) {
          const int o = opp_[3 * comp[i] + k];
          if (o >= 0 && !reached[o / 3]) {
            reached[o / 3] = 1;
            comp.push_back(o / 3);
          }
        }
      std::sort(comp.begin(), comp.end());
      if (!label_component(comp)) return false;
      progress.check();
    }
    build_coarse(coarse, detail, coarse_opp);
    return reason_.empty();
  }

  const std::string& reason() const { return reason_; }

 private:
  bool failure(const std::string& why) {
    if (reason_.empty()) reason_ = "level " + std::to_string(level_ + 1) + ": " + why;
    return false;
  }

  // Valence that an odd vertex of a 1-to-4 split must have: 6, or 4 on the boundary (3 faces).
  bool regular(int v) const { return face_count_[v] == (boundary_[v] ? 3 : 6); }
  int valence(int v) const { return face_count_[v] + (boundary_[v] ? 1 : 0); }

  // The even vertex of the corner across half-edge 3 f + i of middle triangle f.
  int corner_even(int f, int i) const {
    const int o = opp_[3 * f + i];
    return fine_.faces[o / 3][(o % 3 + 2) % 3];
  }

  std::string role(int f, signed char type) const {
    if (type == kMiddle) return "the middle triangle";
    return "the corner at vertex " + std::to_string(fine_.faces[f][type]);
  }

  bool label_component(const std::vector<int>& comp) {
    // An extraordinary vertex must be even: it pins the decomposition. Without one, every valid
    // decomposition makes the component's first face the middle triangle or one of three corners: all four
    // are tried and the canonical one kept.
    int pin = -1;
    Hypothesis pinned;
    for (int f : comp)
      for (int i = 0; i < 3; ++i) {
        const int v = fine_.faces[f][i];
        if (!regular(v) && (pin < 0 || v < pin)) {
          pin = v;
          pinned = {f, static_cast<signed char>(i)};
        }
      }
    std::vector<Hypothesis> hyps;
    if (pin >= 0) {
      hyps.push_back(pinned);
    } else {
      for (int t : {3, 0, 1, 2}) hyps.push_back({comp[0], static_cast<signed char>(t)});
    }
    if (hyps.size() == 1) {
      const Attempt a = attempt(hyps[0], false);
      return a.ok || failure(a.reason);
    }
    int best = -1;
    double best_energy = 0;
    std::vector<Vec3> best_evens;
    std::string first_reason;
    double second_gap = INFINITY;
    auto less = [](const Vec3& x, const Vec3& y) { return std::tie(x.x, x.y, x.z) < std::tie(y.x, y.y, y.z); };
    for (size_t s = 0; s < hyps.size(); ++s) {
      reset(comp);
      const Attempt a = attempt(hyps[s], true);
      if (!a.ok) {
        if (first_reason.empty()) first_reason = a.reason;
        continue;
      }
      std::vector<Vec3> evens;
      for (int v : verts_)
        if (label_[v] == kEven) evens.push_back(fine_.points[v]);
      std::sort(evens.begin(), evens.end(), less);
      bool better = best < 0;
      if (!better) {
        const double tol = 1e-9 * std::max(best_energy, a.energy);
        if (a.energy < best_energy - tol) better = true;
        else if (std::abs(a.energy - best_energy) <= tol)
          better = std::lexicographical_compare(evens.begin(), evens.end(), best_evens.begin(), best_evens.end(), less);
        const double hi = std::max(best_energy, a.energy), lo = std::min(best_energy, a.energy);
        second_gap = std::min(second_gap, hi > 0 ? (hi - lo) / hi : 0);
      }
      if (better) {
        best = static_cast<int>(s);
        best_energy = a.energy;
        best_evens = std::move(evens);
      }
    }
    if (best < 0) return failure(first_reason);
    choice_gap_ = std::min(choice_gap_, second_gap);
    if (best != static_cast<int>(hyps.size()) - 1) {
      reset(comp);
      attempt(hyps[best], false);
    }
    return true;
  }

  void reset(const std::vector<int>& comp) {
    for (int f : comp) {
      type_[f] = kUntyped;
      for (int v : fine_.faces[f]) {
        label_[v] = kUnknown;
        ea_[v] = eb_[v] = -1;
      }
    }
  }

  // Types the faces of seed.face's component by propagation from the seed's role, then labels the vertices
  // and finds each odd vertex's coarse edge. queue_ ends as the component's faces in index order.
  Attempt attempt(const Hypothesis& seed, bool want_energy) {
    Attempt res;
    res.reason = type_faces(seed);
    if (res.reason.empty()) res.reason = label_vertices();
    if (res.reason.empty()) res.reason = find_coarse_edges();
    if (!res.reason.empty()) return res;
    res.ok = true;
    if (!want_energy) return res;
    for (int v : verts_) {
      if (label_[v] != kOdd) continue;
      const Vec3 c = fine_.points[v] - midpoint(fine_.points[ea_[v]], fine_.points[eb_[v]]);
      res.energy += norm2(c);
    }
    return res;
  }

  // The faces' roles by propagation across edges (a middle triangle is surrounded by corners, a corner's side
  // edges lead to corners at the same even vertex and its third edge to a middle triangle); the first
  // contradiction, or "".
  std::string type_faces(const Hypothesis& seed) {
    const auto& faces = fine_.faces;
    queue_.clear();
    type_[seed.face] = seed.type;
    queue_.push_back(seed.face);
    for (size_t qi = 0; qi < queue_.size(); ++qi) {
      const int g = queue_[qi];
      const signed char ty = type_[g];
      for (int i = 0; i < 3; ++i) {
        const int o = opp_[3 * g + i];
        signed char want;
        if (ty == kMiddle || i == (ty + 1) % 3) {
          if (o < 0)
            return std::string("face " + std::to_string(g) + " would be " + role(g, ty) + " of a split triangle but its edge (" +
                        std::to_string(faces[g][i]) + ", " + std::to_string(faces[g][(i + 1) % 3]) +
                        ") lies on the boundary");
          want = ty == kMiddle ? static_cast<signed char>((o % 3 + 2) % 3) : kMiddle;
        } else {
          if (o < 0) continue;
          // A side edge of a corner: across it lies the corner at the same even vertex.
          want = static_cast<signed char>(i == ty ? (o % 3 + 1) % 3 : o % 3);
        }
        const int n = o / 3;
        if (type_[n] == kUntyped) {
          type_[n] = want;
          queue_.push_back(n);
        } else if (type_[n] != want) {
          return std::string("face " + std::to_string(n) + " would be both " + role(n, type_[n]) + " and " + role(n, want) +
                      " of a 1-to-4 split (no subdivision connectivity around face " + std::to_string(g) + ")");
        }
      }
    }
    return "";
  }

  // Vertex roles: a corner's split vertex is even, every other vertex odd; the first contradiction, or "".
  std::string label_vertices() {
    const auto& faces = fine_.faces;
    // Later passes read the faces in index order (far fewer cache misses than the search order).
    if (queue_.size() == fine_.faces.size()) std::iota(queue_.begin(), queue_.end(), 0);
    else std::sort(queue_.begin(), queue_.end());
    const std::vector<int>& comp = queue_;
    verts_.clear();
    for (int f : comp) {
      const signed char ty = type_[f];
      for (int i = 0; i < 3; ++i) {
        const int v = faces[f][i];
        const Label want = ty == i ? kEven : kOdd;
        if (label_[v] == kUnknown) {
          label_[v] = want;
          verts_.push_back(v);
        } else if (label_[v] != want) {
          if (want == kOdd && !regular(v))
            return std::string(boundary_[v] ? "boundary vertex " : "vertex ") + std::to_string(v) +
                        " has valence " + std::to_string(valence(v)) + "; as an odd vertex of " + role(f, ty) +
                        " " + std::to_string(f) + " it would need valence " + (boundary_[v] ? "4" : "6");
          return std::string("vertex " + std::to_string(v) + " would have to be both odd and even");
        }
      }
    }
    return "";
  }

  // The coarse edge of each odd vertex: the even vertices of the corners on either side of it in a middle
  // triangle (the same pair from both middle triangles of an interior odd vertex); the first contradiction, or "".
  std::string find_coarse_edges() {
    const auto& faces = fine_.faces;
    const std::vector<int>& comp = queue_;
    for (int f : comp) {
      if (type_[f] != kMiddle) continue;
      const int x[3] = {corner_even(f, 0), corner_even(f, 1), corner_even(f, 2)};
      for (int i = 0; i < 3; ++i) {
        const int m = faces[f][i], a = x[(i + 2) % 3], b = x[i];
        if (a == b)
          return std::string("vertex " + std::to_string(m) + " would split a coarse edge from vertex " + std::to_string(a) +
                      " to itself");
        if (ea_[m] < 0) {
          ea_[m] = a;
          eb_[m] = b;
        } else if (!((ea_[m] == a && eb_[m] == b) || (ea_[m] == b && eb_[m] == a))) {
          return std::string("vertex " + std::to_string(m) + " would be odd with more than two even neighbours (" +
                      std::to_string(ea_[m]) + ", " + std::to_string(eb_[m]) + ", " +
                      std::to_string(ea_[m] == a || eb_[m] == a ? b : a) + ")");
        }
      }
    }
    return "";
  }

  // Lists the coarse level from the labels, then runs its three independent passes at once: the
  // check that the coarse edges are distinct, the coarse faces with their opposite half-edges, and the WCVs
  // with their residuals. Each keeps its first problem; they are reported in that order, as when the passes
  // ran one after another.
  void build_coarse(Level& coarse, DetailLevel& d, std::vector<int>& coarse_opp) {
    const int nv = static_cast<int>(fine_.points.size());
    std::vector<int> coarse_index(nv, -1);
    const auto evens = std::count(label_.begin(), label_.end(), kEven);
    d.even.reserve(evens);
    d.edges.reserve(nv - evens);
    d.odd.reserve(nv - evens);
    for (int v = 0; v < nv; ++v) {
      if (label_[v] != kEven) continue;
      coarse_index[v] = static_cast<int>(d.even.size());
      d.even.push_back(v);
    }
    std::vector<int>& edge_of = coarse_index;  // odd vertex -> its coarse edge (even entries keep their index)
    for (int v = 0; v < nv; ++v) {
      if (label_[v] != kOdd) continue;
      int a = coarse_index[ea_[v]], b = coarse_index[eb_[v]];
      if (a > b) std::swap(a, b);
      edge_of[v] = static_cast<int>(d.edges.size());
      d.edges.push_back({a, b});
      d.odd.push_back(v);
    }
    std::string problem[3];
    int residuals = 0;
    tbb::parallel_invoke([&] { problem[0] = distinct_edges(d); },
                         [&] { problem[1] = coarse_faces(coarse, d, coarse_opp, coarse_index); },
                         [&] { problem[2] = coefficients(coarse, d, residuals); });
    for (const std::string& p : problem)
      if (!p.empty()) {
        failure(p);
        return;
      }
    residual_count_ += residuals;
  }

  // Coarse edges must be distinct: grouped by first endpoint.
  static std::string distinct_edges(const DetailLevel& d) {
    const int nc = static_cast<int>(d.even.size()), ne = static_cast<int>(d.edges.size());
    std::vector<int> off(nc + 1, 0);
    for (const auto& e : d.edges) ++off[e[0] + 1];
    std::partial_sum(off.begin(), off.end(), off.begin());
    std::vector<int> list(ne), fill(off.begin(), off.end() - 1);
    for (int e = 0; e < ne; ++e) list[fill[d.edges[e][0]]++] = e;
    for (int a = 0; a < nc; ++a)
      for (int i = off[a]; i < off[a + 1]; ++i)
        for (int k = i + 1; k < off[a + 1]; ++k)
          if (d.edges[list[i]][1] == d.edges[list[k]][1])
            return "odd vertices " + std::to_string(d.odd[list[i]]) + " and " + std::to_string(d.odd[list[k]]) +
                   " would both split coarse edge (" + std::to_string(d.even[a]) + ", " +
                   std::to_string(d.even[d.edges[list[i]][1]]) + ")";
    return {};
  }

  // The coarse faces (one per middle triangle), each coarse edge's faces and the coarse opposite half-edges,
  // with the checks that they form a valid coarser mesh. `index` maps an even vertex to its coarse index and
  // an odd one to its coarse edge.
  std::string coarse_faces(Level& coarse, DetailLevel& d, std::vector<int>& coarse_opp,
                           const std::vector<int>& index) const {
    const int ne = static_cast<int>(d.edges.size());
    d.edge_faces.assign(ne, {-1, -1});
    const int nf = static_cast<int>(fine_.faces.size());
    coarse.faces.reserve(nf / 4);
    coarse_opp.assign(nf / 4 * 3 + 3, -1);
    std::vector<int> first_half(ne, -1);
    for (int f = 0; f < nf; ++f) {
      if (type_[f] != kMiddle) continue;
      const Tri& t = fine_.faces[f];
      const int cf = static_cast<int>(coarse.faces.size());
      if (cf * 4 >= nf) break;  // more middle triangles than a 1-to-4 split has: reported below
      // Middle triangle (mAB, mBC, mCA) of coarse triangle (A, B, C), same orientation; coarse half-edge
      // 3 cf + i runs along the edge that t[i] splits.
      const int x0 = index[corner_even(f, 0)], x1 = index[corner_even(f, 1)], x2 = index[corner_even(f, 2)];
      coarse.faces.push_back({x2, x0, x1});
      for (int i = 0; i < 3; ++i) {
        const int e = index[t[i]];
        auto& ef = d.edge_faces[e];
        const int h = 3 * cf + i;
        if (ef[0] < 0) {
          ef[0] = cf;
          first_half[e] = h;
        } else if (ef[1] < 0) {
          ef[1] = cf;
          const int g = first_half[e];
          const Tri& p = coarse.faces[g / 3];
          const Tri& q = coarse.faces.back();
          if (p[g % 3] != q[(i + 1) % 3] || p[(g % 3 + 1) % 3] != q[i])
            return "the middle triangles on either side of vertex " + std::to_string(t[i]) +
                   " have opposite orientations";
          coarse_opp[g] = h;
          coarse_opp[h] = g;
        } else {
          return "coarse edge split by vertex " + std::to_string(t[i]) + " would have more than two faces";
        }
      }
    }
    coarse_opp.resize(3 * coarse.faces.size());
    const auto middles = std::count(type_.begin(), type_.end(), kMiddle);
    if (static_cast<int>(coarse.faces.size()) * 4 != nf || middles != static_cast<std::ptrdiff_t>(coarse.faces.size()))
      return std::to_string(nf) + " faces but " + std::to_string(middles) +
             " middle triangles: not every face belongs to a 1-to-4 split";
    for (int e = 0; e < ne; ++e) {
      const int m = d.odd[e];
      if ((d.edge_faces[e][1] >= 0) == static_cast<bool>(boundary_[m]))
        return "vertex " + std::to_string(m) + " lies in the wrong number of middle triangles";
    }
    // Two coarse faces sharing two edges are the same triangle twice (e.g. an octahedron seen as a
    // doubly covered triangle): not a valid coarser mesh.
    for (int cf = 0; cf < static_cast<int>(coarse.faces.size()); ++cf) {
      const Tri& t = coarse.faces[cf];
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        return "coarse face from middle triangle near vertex " + std::to_string(d.even[t[0]]) + " is degenerate";
    }
    // Two coarse faces sharing an edge and all three vertices are the same triangle twice.
    for (int e = 0; e < ne; ++e) {
      const auto& ef = d.edge_faces[e];
      if (ef[1] < 0) continue;
      const Tri &p = coarse.faces[ef[0]], &q = coarse.faces[ef[1]];
      int shared = 0;
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) shared += p[i] == q[k];
      if (shared == 3)
        return "coarse faces " + std::to_string(ef[0]) + " and " + std::to_string(ef[1]) +
               " would have the same three vertices (degenerate coarser mesh)";
    }
    return {};
  }

  // The coarse points (the even ones) and each coarse edge's WCV, with the residual that makes an unmodified
  // WCV synthesise its odd point bit for bit; `residuals` counts the edges that need one.
  std::string coefficients(Level& coarse, DetailLevel& d, int& residuals) const {
    const int nc = static_cast<int>(d.even.size()), ne = static_cast<int>(d.edges.size());
    coarse.points.resize(nc);
    for (int i = 0; i < nc; ++i) coarse.points[i] = fine_.points[d.even[i]];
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
      ++residuals;
      if (!bit_equal(add_residual(w, d.residual[e]), v))
        return "internal: odd vertex " + std::to_string(m) + " cannot be reconstructed bit for bit";
    }
    return {};
  }

 public:
  int residual_count_ = 0;
  double choice_gap_ = INFINITY;

 private:
  const Level& fine_;
  const std::vector<int>& opp_;
  int level_;
  std::vector<int> face_count_;
  std::vector<unsigned char> boundary_;
  std::vector<signed char> type_, label_;
  std::vector<int> ea_, eb_;
  std::vector<int> queue_, verts_;
  std::string reason_;
};

}  // namespace

namespace {

Hierarchy analyze_level0(Level level0, const AnalysisOptions& options, Progress& progress, std::vector<int> opposites) {
  Hierarchy h;
  h.levels.push_back(std::move(level0));
  h.details.emplace_back();
  h.choice_gap.push_back(INFINITY);
  const std::vector<Tri>& faces = h.levels[0].faces;
  if (opposites.size() == 3 * faces.size()) {
    h.opposites = std::move(opposites);
  } else {
    Topology topo;
    const TopologyIssue issue = topo.build(faces, static_cast<int>(h.levels[0].points.size()), false);
    if (issue.kind != TopologyIssue::kNone) {
      h.stop_reason = "level 1: " + issue.describe();
      return h;
    }
    h.opposites = topo.take_opposites();
  }
  progress.check();
  const std::vector<int>* opp = &h.opposites;  // the current finest level's, then each coarser one's
  std::vector<int> coarser;
  while (options.max_levels < 0 || h.num_levels() < options.max_levels) {
    Level coarse;
    DetailLevel detail;
    std::vector<int> coarse_opp;
    Decomposer dec(h.levels.back(), *opp, h.num_levels());
    if (!dec.run(coarse, detail, coarse_opp, progress)) {
      h.stop_reason = dec.reason();
      break;
    }
    h.residual_count += dec.residual_count_;
    h.choice_gap.push_back(dec.choice_gap_);
    h.levels.push_back(std::move(coarse));
    h.details.push_back(std::move(detail));
    coarser = std::move(coarse_opp);
    opp = &coarser;
  }
  if (h.stop_reason.empty()) h.stop_reason = "stopped at the requested maximum of " + std::to_string(options.max_levels) + " levels";
  return h;
}

Hierarchy require_levels(Hierarchy h, const std::string& name, int min_levels) {
  if (h.num_levels() < min_levels) {
    if (h.num_levels() == 0) throw NotSemiregularError(name + ": not semiregular: " + h.stop_reason);
    throw NotSemiregularError(name + ": needs at least " + std::to_string(min_levels) +
                              " subdivision levels, has " + std::to_string(h.num_levels()) + " (" +
                              h.stop_reason + ")");
  }
  return h;
}

}  // namespace

Hierarchy analyze(const Mesh& mesh, const AnalysisOptions& options, Progress& progress, std::vector<int> opposites) {
  return analyze_level0({mesh.points, mesh.faces}, options, progress, std::move(opposites));
}

Hierarchy analyze(Mesh&& mesh, const AnalysisOptions& options, Progress& progress, std::vector<int> opposites) {
  Level level0{std::move(mesh.points), std::move(mesh.faces)};
  mesh.points.clear();
  mesh.faces.clear();
  return analyze_level0(std::move(level0), options, progress, std::move(opposites));
}

Hierarchy analyze_semiregular(const Mesh& mesh, const std::string& name, int min_levels,
                              const AnalysisOptions& options, Progress& progress, std::vector<int> opposites) {
  return require_levels(analyze(mesh, options, progress, std::move(opposites)), name, min_levels);
}

Hierarchy analyze_semiregular(Mesh&& mesh, const std::string& name, int min_levels,
                              const AnalysisOptions& options, Progress& progress, std::vector<int> opposites) {
  return require_levels(analyze(std::move(mesh), options, progress, std::move(opposites)), name, min_levels);
}

}  // namespace hwm
