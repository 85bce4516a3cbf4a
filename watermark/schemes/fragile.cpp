#include "schemes/fragile.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <numeric>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include <optional>

#include "core/error.h"
#include "schemes/edge_order.h"
#include "schemes/scalar_costa.h"

namespace hwm {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
// Lookup tables on gr_k: value ranges of width 1/512 in the paper's scheme (gr is about 0.58 on equilateral
// triangles), wider with a tolerance; folded onto 1024 entries and scrambled by K_t_theta / K_t_r.
constexpr double kPaperRatioBin = 1.0 / 512.0;
constexpr double kTolerantRatioBin = 1.0 / 64.0;
constexpr int kTableSize = 1024;
// Tolerant scheme (docs/fragile.md): the safety factor on every bound, and the frame turn the cells leave
// room for (in units of Dis): |c| turn <= kTurnBudget.
constexpr double kSafety = 1.25;
constexpr double kTurnBudget = 3;
// The lattice's cell in units of Dis: half a cell covers the change of c (2 Dis) and the frame's turn
// (kTurnBudget Dis) with the safety factor.
constexpr double kCellPerDis = 2 * kSafety * (2 + kTurnBudget);
// Default storage error per coordinate, in units of the RMS distance S of the level-1 points to their
// centroid: 6 decimals for S >= 0.42, float32 and 7 significant digits for coordinates up to 2.4 S.
constexpr double kDefaultStorage = 1.2e-6;

struct Tables {
  std::vector<int> map_theta, map_r_inverse;  // l -> symbol for theta; symbol -> l for r
  std::vector<int> map_r;                     // l -> symbol for r (and for a lattice cell's residue)
  std::vector<int> scramble_theta, scramble_r;
  std::vector<double> dither_theta, dither_r;
  std::vector<int> expected;  // tolerant: per table entry, the symbol its edges carry
  std::vector<std::array<double, 3>>
      dither_cell;       // tolerant: per table entry, the lattice's dither (in cells)
  ScalarCosta theta, r;  // templates (dither set per edge)
};

Tables make_tables(const Keys& keys, int M, const FragileSteps& s) {
  Tables t;
  t.map_theta = keyed_permutation(keys.get(KeyId::kM1), M);
  t.map_r = keyed_permutation(keys.get(KeyId::kM2), M);
  t.map_r_inverse.resize(M);
  for (int l = 0; l < M; ++l) t.map_r_inverse[t.map_r[l]] = l;
  t.scramble_theta = keyed_permutation(keys.get(KeyId::kTTheta), kTableSize);
  t.scramble_r = keyed_permutation(keys.get(KeyId::kTR), kTableSize);
  if (s.tolerant()) {
    KeyedStream se(keys.get(KeyId::kM1), 1), sd(keys.get(KeyId::kTheta), 1);  // streams 1 (docs/keys.md)
    t.expected.resize(kTableSize);
    for (int& f : t.expected) f = static_cast<int>(se.below(static_cast<std::uint64_t>(M)));
    t.dither_cell.resize(kTableSize);
    for (auto& d : t.dither_cell)
      for (double& x : d) x = sd.uniform(-0.5, 0.5);
    return t;
  }
  KeyedStream st(keys.get(KeyId::kTheta)), sr(keys.get(KeyId::kR));
  t.dither_theta.resize(kTableSize);
  t.dither_r.resize(kTableSize);
  for (double& d : t.dither_theta) d = st.uniform(-s.delta_theta / (2 * M), s.delta_theta / (2 * M));
  for (double& d : t.dither_r) d = sr.uniform(-s.delta_r / (2 * M), s.delta_r / (2 * M));
  t.theta = ScalarCosta{s.delta_theta, M, 0, 0, 90};
  t.r = ScalarCosta{s.delta_r, M, 0, 0};
  return t;
}

// gr_k = |e| / (|l_1| + |l_2|), l_i the median of incident face i from its third vertex to e's midpoint.
double geometric_ratio(const Hierarchy& h, int e) {
  const Level& l = h.levels[1];
  const DetailLevel& d = h.details[1];
  const Vec3 a = l.points[d.edges[e][0]], b = l.points[d.edges[e][1]];
  const Vec3 mid = midpoint(a, b);
  double sum = 0;
  for (int f : d.edge_faces[e]) {
    if (f < 0) continue;
    const Tri& t = l.faces[f];
    for (int k = 0; k < 3; ++k)
      if (t[k] != d.edges[e][0] && t[k] != d.edges[e][1]) sum += norm(l.points[t[k]] - mid);
  }
  return sum > 0 ? norm(b - a) / sum : 0;
}

long long ratio_range(double gr, double bin_width) {
  const double bin = std::floor(gr / bin_width);
  return bin >= 0 && bin <= 1e15 ? static_cast<long long>(bin) : 0;  // NaN too (found by fuzzing)
}
int table_entry(const std::vector<int>& scramble, long long range) {
  return scramble[static_cast<size_t>(range % kTableSize)];
}
// How far moves of up to Dis can take gr (tolerant scheme): |e| changes by 2 Dis, the midline sum by 4 Dis,
// that is 4 gr Dis / |e| of |e|; q = Dis / |e|.
double ratio_slack(double gr, double q) {
  const double den = 1 - 4 * q * gr;
  return den > 0 ? kSafety * gr * q * (2 + 4 * gr) / den : INFINITY;
}

struct EdgeFrame {
  Vec3 e_dir;  // unit edge direction, oriented so that c . e_dir >= 0
  Vec3 n_dir;  // unit vector perpendicular to e in the plane of c and e
  double len = 0, norm_c = 0, theta = 0, ratio = 0;
};

// The paper's primitives of edge e for WCV c: theta (degrees, acute) and r = |c| / |e|.
EdgeFrame frame(const Hierarchy& h, int e, const Vec3& c) {
  const Level& l = h.levels[1];
  const DetailLevel& d = h.details[1];
  const Vec3 ev = l.points[d.edges[e][1]] - l.points[d.edges[e][0]];
  EdgeFrame f;
  f.len = norm(ev);
  f.e_dir = ev / f.len;
  f.norm_c = norm(c);
  double along = dot(c, f.e_dir);
  if (along < 0) {
    f.e_dir = -f.e_dir;
    along = -along;
  }
  const Vec3 perp = c - f.e_dir * along;
  const double pn = norm(perp);
  f.n_dir = pn > 0 ? perp / pn : canonical_direction(h, 1, e);
  f.theta = f.norm_c > 0 ? std::atan2(pn, along) * kDeg : 0.0;  // acute angle in [0, 90]
  f.ratio = f.len > 0 ? f.norm_c / f.len : 0;
  return f;
}

// Each vertex's faces in increasing order (compressed rows), so that the faces around an edge's two ends
// are a merge of two sorted lists, summed in increasing face order.
LevelOneStars level_one_stars(const Hierarchy& h) {
  const Level& l = h.levels[1];
  const size_t nv = l.points.size();
  LevelOneStars s;
  s.first.assign(nv + 1, 0);
  s.star.resize(3 * l.faces.size());
  for (const Tri& t : l.faces)
    for (int k = 0; k < 3; ++k) ++s.first[t[k] + 1];
  for (size_t v = 0; v < nv; ++v) s.first[v + 1] += s.first[v];
  std::vector<int> fill(s.first.begin(), s.first.end() - 1);
  for (size_t f = 0; f < l.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) s.star[fill[l.faces[f][k]]++] = static_cast<int>(f);
  return s;
}

double face_perimeter(const Level& l, const Tri& t) {
  return norm(l.points[t[1]] - l.points[t[0]]) + norm(l.points[t[2]] - l.points[t[1]]) +
         norm(l.points[t[0]] - l.points[t[2]]);
}

// Tolerant scheme: the local length of each edge, the mean edge length of the level-1 faces around both
// ends of e_k; their median is the lattice's unit (a size the mark does not change and crops barely move).
// `perimeters`, when given, receives each level-1 face's perimeter (as local_frame computes it); `stars`,
// when given, are level_one_stars(h).
std::vector<double> local_lengths(const Hierarchy& h, std::vector<double>* perimeters = nullptr,
                                  const LevelOneStars* stars = nullptr) {
  const Level& l = h.levels[1];
  const DetailLevel& d = h.details[1];
  const size_t ne = d.edges.size();
  std::vector<double> out(ne);
  std::vector<double> perimeter(l.faces.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, l.faces.size(), 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t f = r.begin(); f < r.end(); ++f) perimeter[f] = face_perimeter(l, l.faces[f]);
  });
  LevelOneStars built;
  if (!stars) {
    built = level_one_stars(h);
    stars = &built;
  }
  const std::vector<int>& first = stars->first;
  const std::vector<int>& star = stars->star;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, ne, 4096), [&](const tbb::blocked_range<size_t>& range) {
  for (size_t e = range.begin(); e < range.end(); ++e) {
    const int a = d.edges[e][0], b = d.edges[e][1];
    int i = first[a], j = first[b], count = 0;
    const int ie = first[a + 1], je = first[b + 1];
    double sum = 0;
    while (i < ie || j < je) {
      int f;
      if (j >= je || (i < ie && star[i] < star[j])) {
        f = star[i++];
      } else if (i >= ie || star[j] < star[i]) {
        f = star[j++];
      } else {
        f = star[i++];
        ++j;
      }
      // A face listed twice at one vertex (a degenerate triangle) counts once, as sort + unique did.
      while (i < ie && star[i] == f) ++i;
      while (j < je && star[j] == f) ++j;
      sum += perimeter[f];
      ++count;
    }
    out[e] = count == 0 ? 0 : sum / (3.0 * static_cast<double>(count));
  }
  });
  if (perimeters) *perimeters = std::move(perimeter);
  return out;
}

// Tolerant scheme: an orthonormal frame of edge k from level-1 points and the faces' winding only (the mark
// moves neither, reordering and similarities keep both): t along e as the larger incident face winds it, n
// the incident faces' area-weighted normal made perpendicular to t, b = n x t. `turn` bounds the frame's
// rotation when every point moves by Dis = 1; `tie` and `tie_slack` (per unit Dis) tell how close the two
// faces' areas are, where storage could make the other face the larger and flip t and b.
struct LocalFrame {
  Vec3 t, b, n;
  double edge = 0, turn = INFINITY, tie = INFINITY, tie_slack = 0;
};
// `perimeters`, when given, holds every level-1 face's face_perimeter (the same values, computed once).
LocalFrame local_frame(const Hierarchy& h, int e, const std::vector<double>* perimeters = nullptr) {
  const Level& l = h.levels[1];
  const DetailLevel& d = h.details[1];
  const int va = d.edges[e][0], vb = d.edges[e][1];
  LocalFrame fr;
  const Vec3 ev = l.points[vb] - l.points[va];
  fr.edge = norm(ev);
  Vec3 normal{};
  double area[2] = {-1, -1}, perimeter[2] = {0, 0};
  int forward[2] = {0, 0};  // +1 when face i winds a -> b
  for (int i = 0; i < 2; ++i) {
    const int f = d.edge_faces[e][i];
    if (f < 0) continue;
    const Tri& t = l.faces[f];
    const Vec3 nf = cross(l.points[t[1]] - l.points[t[0]], l.points[t[2]] - l.points[t[0]]);
    normal += nf;
    area[i] = norm(nf) / 2;
    perimeter[i] = perimeters ? (*perimeters)[f] : face_perimeter(l, t);
    for (int k = 0; k < 3; ++k)
      if (t[k] == va) forward[i] = t[(k + 1) % 3] == vb ? 1 : -1;
  }
  const int ref = area[0] >= area[1] ? 0 : 1;
  if (!(fr.edge > 0) || area[ref] <= 0 || forward[ref] == 0) return fr;
  fr.t = ev / fr.edge * static_cast<double>(forward[ref]);
  const Vec3 perp = normal - fr.t * dot(normal, fr.t);
  const double pn = norm(perp);
  if (!(pn > 0)) return fr;
  fr.n = perp / pn;
  fr.b = cross(fr.n, fr.t);
  if (area[0] >= 0 && area[1] >= 0) {
    fr.tie = std::abs(area[0] - area[1]);
    fr.tie_slack = perimeter[0] + perimeter[1];
  }
  // Per unit of Dis (small angles: asin x <= 1.01 x for x <= 0.1): t turns by 2 / |e|; the summed normal
  // (each face's cross product changes by at most 2 Dis times its perimeter) by 2 (P1 + P2) / |perp|, plus
  // what t's turn does to its projection, 2 / |e| |N| / |perp|.
  fr.turn = 1.01 * (2 / fr.edge * (1 + norm(normal) / pn) + 2 * (perimeter[0] + perimeter[1]) / pn);
  return fr;
}

// The lattice residue pattern: codeword (i, j, k) carries residue (i + a j + b k) mod M, with a and b chosen
// so that the codewords of one residue are spread as evenly as the integer lattice allows (the longest
// shortest vector among 1 <= a, b <= 16).
struct Pattern {
  long long a = 1, b = 1;
};
Pattern residue_pattern(int M) {
  Pattern best;
  double best_len = -1;
  const long long lim = std::min<long long>(16, M - 1);
  for (long long a = 1; a <= lim; ++a)
    for (long long b = a; b <= lim; ++b) {
      double shortest = INFINITY;
      for (long long j = -4; j <= 4; ++j)
        for (long long k = -4; k <= 4; ++k) {
          // i = -(a j + b k) mod M, taken in (-M/2, M/2]
          long long i = -((a * j + b * k) % M);
          i = ((i % M) + M) % M;
          if (i > M / 2) i -= M;
          if (i == 0 && j == 0 && k == 0) {
            shortest = std::min(shortest, static_cast<double>(M));
            continue;
          }
          shortest = std::min(shortest, std::sqrt(static_cast<double>(i * i + j * j + k * k)));
        }
      if (shortest > best_len) {
        best_len = shortest;
        best = {a, b};
      }
    }
  return best;
}
int residue(const Pattern& p, int M, long long i, long long j, long long k) {
  const long long r = (i + p.a * j + p.b * k) % M;
  return static_cast<int>(r < 0 ? r + M : r);
}

// Coordinates of c in the local frame.
std::array<double, 3> local_coordinates(const LocalFrame& f, const Vec3& c) {
  return {dot(c, f.t), dot(c, f.b), dot(c, f.n)};
}

struct Reading {
  bool valid = false;
  int symbol = -1;
};

// The paper's scheme: theta's symbol must equal r's, both with the dithers of value range `range`.
Reading read_paper(const Tables& t, double theta, double ratio, long long range) {
  ScalarCosta qt = t.theta, qr = t.r;
  qt.dither = t.dither_theta[table_entry(t.scramble_theta, range)];
  qr.dither = t.dither_r[table_entry(t.scramble_r, range)];
  const int st = t.map_theta[qt.symbol_of(theta)], sr = t.map_r[qr.symbol_of(ratio)];
  return {st == sr, sr};
}

// Dis in cells: the lattice step is kCellPerDis Dis (lattice_steps).
constexpr double kDisPerCell = 1.0 / kCellPerDis;

// The tolerant scheme: the symbol of the lattice cell holding v (in cells) must be the one expected in
// `range`, and v must lie within the edge's own error bound of the cell's centre, the codeword u that the
// embedder put there: moves of up to Dis change c by 2 Dis and turn the frame by turn Dis per unit
// of |c|, so v is at most kSafety (2 + |u| cell turn) Dis from u, Euclidean. `cell_turn` is the cell times
// the frame's turn (LocalFrame::turn); where the bound reaches half a cell (the codeword of an unguaranteed
// edge, |c| turn > kTurnBudget), the whole cell reads as before.
Reading read_lattice(const Tables& t, const Pattern& p, int M, const std::array<double, 3>& v,
                     long long range, double cell_turn) {
  const int entry = table_entry(t.scramble_theta, range);
  long long idx[3];
  double u[3], off2 = 0;
  for (int c = 0; c < 3; ++c) {
    const double q = std::floor(v[c] - t.dither_cell[entry][c] + 0.5);
    if (!(std::abs(q) < 1e15)) return {};
    idx[c] = static_cast<long long>(q);
    u[c] = q + t.dither_cell[entry][c];
    off2 += (v[c] - u[c]) * (v[c] - u[c]);
  }
  const int sym = t.map_r[residue(p, M, idx[0], idx[1], idx[2])];
  const double window =
      kSafety * (2 + std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * cell_turn) * kDisPerCell;
  const bool inside = !(window < 0.5) || off2 <= window * window;
  return {sym == t.expected[entry] && inside, sym};
}

// Sizes of level 1 that the mark does not change: the median local length (the lattice's unit), the RMS
// distance of the points to their centroid (the default storage error's scale), the largest coordinate.
struct LevelOneScale {
  double unit = 0, rms = 0, max_abs = 0;
};
LevelOneScale level_one_scale(const Hierarchy& h, const std::vector<double>& lengths) {
  LevelOneScale s;
  const Level& l = h.levels[1];
  // The median beside the sums over the points (each in its own serial order).
  tbb::parallel_invoke([&] { s.unit = median_length(lengths); },
                       [&] {
                         Vec3 c{};
                         for (const Vec3& p : l.points) {
                           c += p;
                           s.max_abs = std::max({s.max_abs, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
                         }
                         c = c / static_cast<double>(std::max<size_t>(1, l.points.size()));
                         double sum = 0;
                         for (const Vec3& p : l.points) sum += norm2(p - c);
                         s.rms = std::sqrt(sum / static_cast<double>(std::max<size_t>(1, l.points.size())));
                       });
  return s;
}

// The cells of a lattice row (i, j fixed, k = k0 + t) carrying a wanted residue: r(t) = r0 + s t mod M with
// s = b mod M, solved as a congruence once per difference want - r0 (a table of M entries): with
// g = gcd(s, M), t = t0 + n M / g where a solution exists. Successive rows (j + 1) step r0 by a mod M.
struct RowSolver {
  int M = 1, period = 1, step_j = 0;
  std::vector<int> first_t;  // by (want - r0) mod M: the least t >= 0, or -1
  RowSolver() = default;
  RowSolver(const Pattern& p, int symbols) : M(symbols), first_t(symbols, -1) {
    const int s = static_cast<int>(((p.b % M) + M) % M);
    step_j = static_cast<int>(((p.a % M) + M) % M);
    const int g = std::gcd(s, M);
    period = M / g;
    for (int t = 0; t < period; ++t) {
      const int diff = static_cast<int>((static_cast<long long>(s) * t) % M);
      if (first_t[diff] < 0) first_t[diff] = t;
    }
  }
  int first(int r0, int want) const { return first_t[want >= r0 ? want - r0 : want - r0 + M]; }
  int next_row(int r0) const { return r0 + step_j >= M ? r0 + step_j - M : r0 + step_j; }
};

class FragileMarker : public LevelMarker {
 public:
  FragileMarker(const Hierarchy& h, const Keys& keys, const FragileOptions& o, const FragileSteps& s)
      : steps_(s),
        tables_(make_tables(keys, o.symbols, steps_)),
        pattern_(residue_pattern(o.symbols)),
        row_(pattern_, o.symbols),
        o_(o) {
    const int ne = static_cast<int>(h.details[1].edges.size());
    symbol_.assign(ne, -1);
    // The cells of the 5x5x5 box around a base cell, by the residue they add to the base cell's, each list
    // in lexicographic order: the candidates of the two smallest boxes without scanning their rows.
    const int M = o.symbols;
    box_first_.assign(M + 1, 0);
    std::vector<std::array<int, 3>> all;
    for (int di = -2; di <= 2; ++di)
      for (int dj = -2; dj <= 2; ++dj)
        for (int dk = -2; dk <= 2; ++dk) all.push_back({di, dj, dk});
    std::vector<int> res(all.size());
    for (size_t c = 0; c < all.size(); ++c) {
      res[c] = residue(pattern_, M, all[c][0], all[c][1], all[c][2]);
      ++box_first_[res[c] + 1];
    }
    for (int r = 0; r < M; ++r) box_first_[r + 1] += box_first_[r];
    box_cells_.resize(all.size());
    std::vector<int> fill(box_first_.begin(), box_first_.end() - 1);
    for (size_t c = 0; c < all.size(); ++c) box_cells_[fill[res[c]]++] = all[c];
  }
  int level() const override { return 1; }
  bool marked(int) const override { return true; }
  void embed(Hierarchy& h) override {
    const int ne = static_cast<int>(h.details[1].edges.size());
    range_.resize(ne);
    if (steps_.tolerant() && !unit_) unit_ = level_one_scale(h, local_lengths(h, &perimeters_)).unit;
    if (steps_.tolerant()) cell_ = steps_.lattice_step * *unit_;
    const std::vector<double>* perimeters = perimeters_.empty() ? nullptr : &perimeters_;
    // Each edge's new WCV depends on level-1 points and its own WCV only, so the edges are worked out and set
    // in parallel, and their moves listed in edge order afterwards (the same result for any thread count).
    std::vector<Target> target(ne);
    const Hierarchy& ch = h;
    tbb::parallel_for(tbb::blocked_range<int>(0, ne, 2048), [&](const tbb::blocked_range<int>& r) {
      for (int e = r.begin(); e < r.end(); ++e) {
        range_[e] = ratio_range(geometric_ratio(ch, e), steps_.ratio_bin);
        target[e] = steps_.tolerant() ? embed_lattice(ch, e, local_frame(ch, e, perimeters)) : embed_paper(ch, e);
      }
    });
    tbb::parallel_for(tbb::blocked_range<int>(0, ne, 4096), [&](const tbb::blocked_range<int>& r) {
      for (int e = r.begin(); e < r.end(); ++e) {
        Target& t = target[e];
        if (!t.apply) continue;
        const Vec3 move = t.wcv - h.details[1].wcv[e];
        h.set_wcv(1, e, t.wcv);
        t.wcv = move;  // what set() lists
      }
    });
    deltas_.reserve(deltas_.size() + ne);
    int far = 0;
    for (int e = 0; e < ne; ++e) {
      unguaranteed_ += target[e].unguaranteed;
      unmarked_ += target[e].unguaranteed && !target[e].apply;
      far += target[e].far;
      if (target[e].apply) deltas_.emplace_back(e, target[e].wcv);
    }
    // Every new WCV is a codeword (the nearest admissible one or, unguaranteed, the nearest of any) at the
    // centre of a cell carrying the edge's symbol, half a cell from any other cell. The point stored exactly
    // gives it back within a few ulps of the coordinates (below 1e-5 cells when the coordinates are under
    // 1e9 cells and the codewords under 2^20), read in the same frame and range, which depend on level 1's
    // points only, final and unchanged; an edge with a degenerate frame reads as unmarked either way. So
    // no point stored exactly can lose its symbol unless some edge was that far out.
    double max_abs = 0;
    for (const Vec3& q : h.levels[1].points) max_abs = std::max({max_abs, std::abs(q.x), std::abs(q.y), std::abs(q.z)});
    exact_ = steps_.tolerant() && cell_ > 0 && far == 0 && max_abs / cell_ < 1e9;
  }
  bool reads_back_exactly() const override { return exact_; }
  // The embedded symbol must come back, valid, from the point as the file will hold it.
  bool keeps(const Hierarchy& h, int e, const Vec3& p) const override {
    const Vec3 c = wcv_for(h, 1, e, p);
    Reading r;
    if (steps_.tolerant()) {
      // The frame again, from level 1's points, which are final and unchanged since embed() (keeping the
      // frames of every edge would take about 80 bytes per input vertex).
      const LocalFrame fr = local_frame(h, e, perimeters_.empty() ? nullptr : &perimeters_);
      if (!std::isfinite(fr.turn)) return true;  // nothing was embedded there
      auto v = local_coordinates(fr, c);
      for (double& x : v) x /= cell_;
      r = read_lattice(tables_, pattern_, o_.symbols, v, range_[e], cell_ * fr.turn);
    } else {
      const EdgeFrame f = frame(h, e, c);
      r = read_paper(tables_, f.theta, f.ratio, range_[e]);
    }
    return r.valid && r.symbol == symbol_[e];
  }
  int unguaranteed() const { return unguaranteed_; }
  int unmarked() const { return unmarked_; }
  // Level 1's unit length and face perimeters when the caller measured them already (level 1 is final by
  // then).
  void set_level_one(double unit, std::vector<double> perimeters) {
    unit_ = unit;
    perimeters_ = std::move(perimeters);
  }

 private:
  // What embedding does to one edge: its new WCV (unless nothing could be embedded there) and whether the
  // codeword's margin is not guaranteed.
  struct Target {
    Vec3 wcv{};
    bool apply = false, unguaranteed = false;
    // Local coordinates of 2^20 cells or more, or no codeword found: reads_back_exactly() makes no promise.
    bool far = false;
  };
  // Eqs. (4) to (6): theta to its nearest codeword (symbol s), r to the nearest codeword carrying s.
  Target embed_paper(const Hierarchy& h, int e) {
    const int M = o_.symbols;
    const Vec3 c = h.details[1].wcv[e];
    const EdgeFrame f = frame(h, e, c);
    ScalarCosta qt = tables_.theta, qr = tables_.r;
    qt.dither = tables_.dither_theta[table_entry(tables_.scramble_theta, range_[e])];
    qr.dither = tables_.dither_r[table_entry(tables_.scramble_r, range_[e])];
    const long long k = qt.nearest_index(f.theta);
    const int s = tables_.map_theta[k % M];
    const double theta_hat = f.theta + o_.alpha_theta * (qt.codeword(k) - f.theta);  // eq. (5)
    double u = qr.nearest_with_symbol(f.ratio, tables_.map_r_inverse[s]);            // eq. (6)
    if (!std::isfinite(u)) u = f.ratio;
    const double r_hat = f.ratio + o_.alpha_r * (u - f.ratio);
    const double t = theta_hat / kDeg;
    const Vec3 dir = f.e_dir * std::cos(t) + f.n_dir * std::sin(t);  // rotation in the plane of c and e
    symbol_[e] = s;
    return {dir * (r_hat * f.len), true, false};
  }
  // Tolerant scheme: c moves onto the nearest lattice codeword whose cell carries the expected symbol and
  // whose margin (half a cell, 2 + kTurnBudget times Dis with the safety factor) covers the change of c
  // (2 Dis) and the frame's turn (|c| turn Dis).
  Target embed_lattice(const Hierarchy& h, int e, const LocalFrame& fr) {
    const int M = o_.symbols;
    const Vec3 c = h.details[1].wcv[e];
    const int entry = table_entry(tables_.scramble_theta, range_[e]);
    const int want = tables_.map_r_inverse[tables_.expected[entry]];
    symbol_[e] = tables_.expected[entry];
    if (!std::isfinite(fr.turn) || !(cell_ > 0))  // a degenerate frame: the edge is read as invalid
      return {{}, false, true};
    std::array<double, 3> v = local_coordinates(fr, c);
    for (double& x : v) x /= cell_;
    if (!(std::abs(v[0]) < 1e15 && std::abs(v[1]) < 1e15 && std::abs(v[2]) < 1e15))  // absurd scale: no lattice cell
      return {{}, false, true, true};
    // Within 2^20 cells, rounding cannot blur the margins the shortcuts below and reads_back_exactly() use.
    const bool near = std::abs(v[0]) < 1048576.0 && std::abs(v[1]) < 1048576.0 && std::abs(v[2]) < 1048576.0;
    const auto& dith = tables_.dither_cell[entry];
    long long base[3];
    for (int k = 0; k < 3; ++k) base[k] = static_cast<long long>(std::floor(v[k] - dith[k] + 0.5));
    double best = INFINITY, best_any = INFINITY;
    std::array<double, 3> pick{}, pick_any{};
    // The box of the given radius is scanned in a fixed order, and the first of equally near codewords
    // wins: the nearest admissible one (its norm within the turn budget) and the nearest of any. Two
    // prunings leave that choice as a full scan makes it. A row is skipped when its distance so far exceeds
    // `bound`, the distance of an admissible codeword known beforehand, or reaches the best found so far
    // (a sum of squares never falls below its partial sums, in floating point too). Along a row the residue
    // steps by b mod M, so the cells carrying the wanted residue are found by solving the congruence.
    auto scan = [&](long long radius, double bound) {
      for (long long di = -radius; di <= radius; ++di) {
        const long long i = base[0] + di;
        const double dx = i + dith[0] - v[0], dx2 = dx * dx;
        if (dx2 > bound || dx2 >= best) continue;
        int r0 = residue(pattern_, M, i, base[1] - radius, base[2] - radius);
        for (long long dj = -radius; dj <= radius; ++dj, r0 = row_.next_row(r0)) {
          const long long j = base[1] + dj;
          const double dy = j + dith[1] - v[1], dxy2 = dx2 + dy * dy;
          if (dxy2 > bound || dxy2 >= best) continue;
          const int t0 = row_.first(r0, want);
          if (t0 < 0) continue;
          for (long long t = t0; t <= 2 * radius; t += row_.period) {
            const long long k = base[2] - radius + t;
            const std::array<double, 3> u = {i + dith[0], j + dith[1], k + dith[2]};
            const double d2 =
                (u[0] - v[0]) * (u[0] - v[0]) + (u[1] - v[1]) * (u[1] - v[1]) + (u[2] - v[2]) * (u[2] - v[2]);
            if (d2 < best_any) {
              best_any = d2;
              pick_any = u;
            }
            if (d2 < best) {
              const double cn = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * cell_;
              if (cn * fr.turn <= kTurnBudget) {
                best = d2;
                pick = u;
              }
            }
          }
        }
      }
    };
    // The nearest admissible codeword of the box of radius 1 or 2, the first of equally near ones in the
    // scan's (lexicographic) order: the scan's pick there (its prunings never drop a nearer codeword). The
    // cells carrying the wanted residue are looked up, not scanned.
    const int delta = (want - residue(pattern_, M, base[0], base[1], base[2]) + M) % M;
    const auto nearest_in_box = [&](int radius) {
      best = INFINITY;
      for (int c = box_first_[delta]; c < box_first_[delta + 1]; ++c) {
        const std::array<int, 3>& o = box_cells_[c];
        if (std::abs(o[0]) > radius || std::abs(o[1]) > radius || std::abs(o[2]) > radius) continue;
        const long long i = base[0] + o[0], j = base[1] + o[1], k = base[2] + o[2];
        const std::array<double, 3> u = {i + dith[0], j + dith[1], k + dith[2]};
        const double d2 =
            (u[0] - v[0]) * (u[0] - v[0]) + (u[1] - v[1]) * (u[1] - v[1]) + (u[2] - v[2]) * (u[2] - v[2]);
        if (d2 < best) {
          const double cn = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * cell_;
          if (cn * fr.turn <= kTurnBudget) {
            best = d2;
            pick = u;
          }
        }
      }
    };
    // The 3x3x3 box gives the bound (usually an admissible codeword within it); the boxes of radius 3, 6,
    // 12, ... are then scanned until a codeword is found, as the search always did.
    nearest_in_box(1);
    const double bound = best;
    // A box's admissible best is the radius-3 scan's answer too when every codeword outside the box lies
    // farther (on the 65k bunny 54% of the edges stop at radius 1, 45% at radius 2). Outside the
    // box of radius R some coordinate is R + 1 cells from the base cell, whose centre is within half a cell
    // of v: at least R + 1 - f_c away, f_c that coordinate's offset from the base cell's centre. The ties
    // within the box are broken in the same lexicographic order by both scans, so the pick is the same
    // codeword. Coordinates beyond 2^20 cells take the full scan.
    const auto outside = [&](double reach) {
      if (!near) return -HUGE_VAL;
      double lo = INFINITY;
      for (int k = 0; k < 3; ++k) {
        const double g = reach - std::abs(static_cast<double>(base[k]) + dith[k] - v[k]);
        lo = std::min(lo, g * g);
      }
      return lo - 1e-6;
    };
    const auto wcv_at = [&](const std::array<double, 3>& u) {
      return (fr.t * u[0] + fr.b * u[1] + fr.n * u[2]) * cell_;
    };
    if (best < outside(2)) return {wcv_at(pick), true, false};
    nearest_in_box(2);
    if (best < outside(3)) return {wcv_at(pick), true, false};
    best = best_any = INFINITY;  // the larger boxes go on from the radius-3 scan's best
    for (long long radius = 3; !std::isfinite(best_any) || (radius == 3 && !std::isfinite(best));
         radius *= 2) {
      scan(radius, radius == 3 ? bound : INFINITY);
      if (radius > 1024) break;
    }
    const bool unguaranteed = !std::isfinite(best);
    if (unguaranteed) pick = pick_any;
    const bool far = !near || !std::isfinite(unguaranteed ? best_any : best);
    return {wcv_at(pick), true, unguaranteed, far};
  }

  FragileSteps steps_;
  Tables tables_;
  Pattern pattern_;
  RowSolver row_;
  std::vector<int> box_first_;                 // by added residue: where its cells start in box_cells_
  std::vector<std::array<int, 3>> box_cells_;  // offsets from the base cell, |offset| <= 2
  FragileOptions o_;
  std::vector<int> symbol_;
  std::vector<long long> range_;
  double cell_ = 0;
  std::optional<double> unit_;
  std::vector<double> perimeters_;  // level 1's face perimeters, with unit_ (tolerant steps)
  int unguaranteed_ = 0, unmarked_ = 0;
  bool exact_ = false;
};

void check_options(const FragileOptions& o) {
  if (o.symbols < 2 || o.symbols > 4096) throw ParameterError("M must be between 2 and 4096");
  if (!(o.alpha_theta > 0 && o.alpha_theta <= 1) || !(o.alpha_r > 0 && o.alpha_r <= 1))
    throw ParameterError("alpha_theta and alpha_r must be in (0, 1]");
  if (!(o.tolerance >= 0) || !std::isfinite(o.tolerance))
    throw ParameterError("the fragile tolerance must be 0 (from the storage) or a positive distance");
}

void check_steps(const FragileSteps& s, int M) {
  if (s.tolerant()) {
    if (!(s.lattice_step > 0) || !std::isfinite(s.lattice_step))
      throw ParameterError("the lattice step must be positive");
  } else {
    if (!(s.delta_theta > 0 && s.delta_theta <= 90 * M)) throw ParameterError("Delta_theta out of range");
    if (!(s.delta_r > 0) || !std::isfinite(s.delta_r)) throw ParameterError("Delta_r must be positive");
  }
  if (!(s.ratio_bin > 0) || !std::isfinite(s.ratio_bin))
    throw ParameterError("the gr value range must be positive");
  if (!(s.rho >= 0) || !std::isfinite(s.rho)) throw ParameterError("rho must be 0 or positive");
}

FragileSteps paper_steps(const FragileOptions& o) {
  FragileSteps s;
  s.delta_theta = o.delta_theta;
  s.delta_r = o.delta_r;
  s.ratio_bin = kPaperRatioBin;
  s.storage = o.paper ? "paper" : "exact";
  return s;
}

// Tolerance classes: the embedder rounds rho = Dis / unit up to the ladder 2^(k / 8), so that a
// verifier that knows nothing of the storage, the precision or the tolerance an output was made for finds its
// steps by trying each class (a wrong class's lattice reads about 1 edge in M). Rounding up costs at most
// 9% more fragile distortion and tolerates a little more. The classes run from 2^-56 to the largest below
// the 0.05 lattice_steps keeps.
constexpr int kClassesPerOctave = 8;
constexpr int kLowestClass = -56 * kClassesPerOctave;
constexpr int kHighestClass = -35;  // 2^(-35/8) = 0.048
// 2^(i / 8), i = 0..7, as exact constants (std::pow need not round alike on every machine).
constexpr double kEighthPowers[kClassesPerOctave] = {1.0,
                                                     1.0905077326652577,
                                                     1.189207115002721,
                                                     1.2968395546510096,
                                                     1.4142135623730951,
                                                     1.5422108254079407,
                                                     1.681792830507429,
                                                     1.8340080864093424};
double class_rho(int k) {
  const int octave = k >= 0 ? k / kClassesPerOctave : -((-k + kClassesPerOctave - 1) / kClassesPerOctave);
  return std::ldexp(kEighthPowers[k - octave * kClassesPerOctave], octave);
}
// The smallest class whose rho is at least `rho` (clamped to the ladder).
int class_of(double rho) {
  if (!(rho > class_rho(kLowestClass))) return kLowestClass;
  int k = static_cast<int>(std::ceil(kClassesPerOctave * std::log2(rho)));
  k = std::clamp(k, kLowestClass, kHighestClass + 1);
  while (k > kLowestClass && class_rho(k - 1) >= rho) --k;
  while (class_rho(k) < rho) ++k;
  return k;
}

// The tolerant steps for Dis over the unit length.
FragileSteps lattice_steps(double rho) {
  if (!(rho > 0 && rho < 0.05))
    throw ParameterError("the fragile tolerance is " + std::to_string(rho) +
                         " of the median level-1 edge length; at most 0.05 can be kept (a smaller "
                         "--fragile-tolerance or --storage, or a coarser mesh)");
  FragileSteps s;
  s.rho = rho;
  s.lattice_step = kCellPerDis * rho;
  // gr ranges of a fixed width, so that a verifier re-deriving another tolerance still reads the same ranges;
  // at the default tolerance about 1 edge in 50 lies near a range boundary (read in both).
  s.ratio_bin = kTolerantRatioBin;
  return s;
}

// One edge as the verifier sees it: coordinates in the frame (mesh units), the frame's tie, gr and |e|.
struct EdgeView {
  std::array<double, 3> v{};
  bool usable = false, near_tie_possible = false;
  double tie = 0, tie_slack = 0, gr = 0, length = 0, theta = 0, ratio = 0, turn = 0;
};

// Valid edges under tolerant steps `s` with the cell `cell` (mesh units); `limit` skips edges more than that
// many cells of `limit_cell` from the origin (the coarse passes of the scale search use a fixed subset);
// `valid` receives the per-edge result.
int count_lattice(const Tables& t, const Pattern& p, int M, const FragileSteps& s, double cell, double dis,
                  const std::vector<EdgeView>& edges, double limit, double limit_cell,
                  std::vector<std::uint8_t>* valid, bool strict = false) {
  // Each edge reads on its own; the count is a sum of integers (the same for any thread count).
  return tbb::parallel_reduce(tbb::blocked_range<size_t>(0, edges.size(), 2048), 0,
                              [&](const tbb::blocked_range<size_t>& range, int count) {
  for (size_t e = range.begin(); e < range.end(); ++e) {
    const EdgeView& ev = edges[e];
    bool ok = false;
    if (ev.usable) {
      if ((std::abs(ev.v[0]) + std::abs(ev.v[1]) + std::abs(ev.v[2])) / limit_cell > limit) continue;
      const std::array<double, 3> c = {ev.v[0] / cell, ev.v[1] / cell, ev.v[2] / cell};
      // gr's own range first, then every range its slack reaches (at most 16 on either side).
      const long long range = ratio_range(ev.gr, s.ratio_bin);
      const double slack = ratio_slack(ev.gr, ev.length > 0 ? dis / ev.length : INFINITY);
      const long long lo = std::max(range - 16, ratio_range(ev.gr - slack, s.ratio_bin));
      const long long hi = std::min(range + 16, ratio_range(ev.gr + slack, s.ratio_bin));
      const std::array<double, 3> flipped = {-c[0], -c[1], c[2]};
      const bool near_tie = !strict && ev.tie <= kSafety * dis * ev.tie_slack;
      auto reads = [&](long long r) {
        return read_lattice(t, p, M, c, r, cell * ev.turn).valid ||
               (near_tie && read_lattice(t, p, M, flipped, r, cell * ev.turn).valid);
      };
      ok = reads(range);
      for (long long r = lo; r <= hi && !ok && !strict; ++r)
        if (r != range) ok = reads(r);
    }
    if (valid) (*valid)[e] = ok;
    count += ok;
  }
  return count;
  }, std::plus<int>());
}

}  // namespace

StorageSpec parse_storage(const std::string& text, const std::string& where) {
  StorageSpec s;
  auto number = [&](const std::string& v, int lo, int hi) {
    int n = -1;
    const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || p != v.data() + v.size() || n < lo || n > hi)
      throw ParameterError(where + ": '" + text + "' needs a whole number from " + std::to_string(lo) +
                           " to " + std::to_string(hi));
    return n;
  };
  if (text == "default")
    s.kind = StorageSpec::Kind::kDefault;
  else if (text == "exact")
    s.kind = StorageSpec::Kind::kExact;
  else if (text == "float32")
    s.kind = StorageSpec::Kind::kFloat32;
  else if (text.rfind("digits:", 0) == 0) {
    s.kind = StorageSpec::Kind::kDigits;
    s.n = number(text.substr(7), 1, 17);
  } else if (text.rfind("decimals:", 0) == 0) {
    s.kind = StorageSpec::Kind::kDecimals;
    s.n = number(text.substr(9), 0, 17);
  } else
    throw ParameterError(where + ": storage takes default, exact, float32, digits:N or decimals:N, not '" +
                         text + "'");
  return s;
}

std::string storage_name(const StorageSpec& s) {
  switch (s.kind) {
    case StorageSpec::Kind::kDefault:
      return "default";
    case StorageSpec::Kind::kExact:
      return "exact";
    case StorageSpec::Kind::kFloat32:
      return "float32";
    case StorageSpec::Kind::kDigits:
      return "digits:" + std::to_string(s.n);
    case StorageSpec::Kind::kDecimals:
      return "decimals:" + std::to_string(s.n);
  }
  return "default";
}

double storage_coordinate_error(const StorageSpec& s, double max_abs_coordinate, double rms_size) {
  const double x = max_abs_coordinate + 2 * rms_size;  // after a translation by up to 2 S
  switch (s.kind) {
    case StorageSpec::Kind::kExact:
      return 0;
    case StorageSpec::Kind::kFloat32:
      return x * 0x1.0p-24;
    case StorageSpec::Kind::kDigits:
      return x * 0.5 * std::pow(10.0, 1 - s.n);
    case StorageSpec::Kind::kDecimals:
      return 0.5 * std::pow(10.0, -s.n);
    case StorageSpec::Kind::kDefault:
      return kDefaultStorage * rms_size;
  }
  return 0;
}

namespace {
// fragile_steps for level-1 sizes already measured.
FragileSteps steps_for(const LevelOneScale& sc, const FragileOptions& o, int precision) {
  if (o.steps) {
    check_steps(*o.steps, o.symbols);
    return *o.steps;
  }
  if (o.paper) return paper_steps(o);
  double coord = o.tolerance > 0 ? o.tolerance / std::sqrt(3.0)
                                 : storage_coordinate_error(o.storage, sc.max_abs, sc.rms);
  if (precision > 0 && sc.max_abs > 0)  // the output's own rounding comes on top
    coord += 0.5 * std::pow(10.0, std::floor(std::log10(sc.max_abs)) + 1 - precision);
  const double dis = coord * std::sqrt(3.0);
  if (!(dis > 0)) return paper_steps(o);
  if (!(sc.unit > 0)) throw NotSemiregularError("level-1 faces of zero size: no tolerance can be derived");
  const double needed = dis / sc.unit;
  const int k = class_of(needed);
  // A tolerance beyond the ladder keeps its own value, for lattice_steps to refuse in its words.
  FragileSteps s = lattice_steps(k <= kHighestClass ? class_rho(k) : needed);
  s.tolerance = s.rho * sc.unit;
  s.tolerance_class = k <= kHighestClass ? k : 0;
  s.coordinate_error = coord;
  s.storage = o.tolerance > 0 ? "tolerance" : storage_name(o.storage);
  check_steps(s, o.symbols);
  return s;
}

}  // namespace

// Non-negative finite doubles order as their bit patterns do, so a histogram of the top 16 bits finds the
// bucket that holds rank n / 2 and only the bucket is selected from (a fifth of nth_element's time at 49k
// lengths); a negative zero, a negative or a non-finite value, or a short list, goes to nth_element.
double median_length(const std::vector<double>& v) {
  if (v.empty()) return 0;
  const size_t k = v.size() / 2;
  const auto select = [](std::vector<double> w, size_t rank) {
    std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(rank), w.end());
    return w[rank];
  };
  if (v.size() < 4096) return select(v, k);
  std::vector<std::uint32_t> count(size_t{1} << 16, 0);
  for (double x : v) {
    if (std::signbit(x) || !std::isfinite(x)) return select(v, k);
    ++count[std::bit_cast<std::uint64_t>(x) >> 48];
  }
  size_t below = 0, bucket = 0;
  while (below + count[bucket] <= k) below += count[bucket++];
  std::vector<double> in;
  in.reserve(count[bucket]);
  for (double x : v)
    if (std::bit_cast<std::uint64_t>(x) >> 48 == bucket) in.push_back(x);
  return select(std::move(in), k - below);
}

FragileSteps fragile_steps(const Hierarchy& h, const FragileOptions& o, int precision, LevelOneStars* stars) {
  if (h.num_levels() < 1) throw NotSemiregularError("the fragile mark needs at least one subdivision level");
  check_options(o);
  if (o.steps || o.paper) return steps_for(LevelOneScale{}, o, precision);
  LevelOneStars built = level_one_stars(h);
  const FragileSteps s = steps_for(level_one_scale(h, local_lengths(h, nullptr, &built)), o, precision);
  if (stars) *stars = std::move(built);
  return s;
}

std::unique_ptr<LevelMarker> make_fragile_marker(const Hierarchy& h, const Keys& keys, const FragileOptions& o,
                                                 int precision, FragileSteps& steps, const LevelOneStars* stars) {
  if (h.num_levels() < 1) throw NotSemiregularError("the fragile mark needs at least one subdivision level");
  check_options(o);
  std::optional<LevelOneScale> sc;
  std::vector<double> ll, perimeters;
  if (!o.steps && !o.paper) ll = local_lengths(h, &perimeters, stars && !stars->first.empty() ? stars : nullptr);
  if (!o.steps && !o.paper) sc = level_one_scale(h, ll);
  steps = steps_for(sc ? *sc : LevelOneScale{}, o, precision);
  auto marker = std::make_unique<FragileMarker>(h, keys, o, steps);
  if (sc) marker->set_level_one(sc->unit, std::move(perimeters));
  return marker;
}

int fragile_unguaranteed_edges(const LevelMarker& marker) {
  const auto* m = dynamic_cast<const FragileMarker*>(&marker);
  return m ? m->unguaranteed() : 0;
}

int fragile_unmarked_edges(const LevelMarker& marker) {
  const auto* m = dynamic_cast<const FragileMarker*>(&marker);
  return m ? m->unmarked() : 0;
}

FragileVerification verify_fragile(const Hierarchy& h, const Keys& keys, const FragileOptions& o,
                                   int precision, const Progress& progress) {
  if (h.num_levels() < 1) throw NotSemiregularError("the fragile mark needs at least one subdivision level");
  check_options(o);
  const DetailLevel& d = h.details[1];
  const int ne = static_cast<int>(d.edges.size());
  const int M = o.symbols;
  // Per-edge quantities that no step changes, and the level-1 sizes the steps derive from (measured once),
  // both at once.
  LevelOneScale sc;
  std::vector<EdgeView> edges(ne);
  tbb::parallel_invoke([&] { sc = level_one_scale(h, local_lengths(h)); }, [&] {
  tbb::parallel_for(tbb::blocked_range<int>(0, ne, 2048), [&](const tbb::blocked_range<int>& range) {
  for (int e = range.begin(); e < range.end(); ++e) {
    EdgeView& ev = edges[e];
    ev.gr = geometric_ratio(h, e);
    const LocalFrame fr = local_frame(h, e);
    ev.length = fr.edge;  // |e|, as frame() measures it
    ev.usable = std::isfinite(fr.turn);
    ev.turn = fr.turn;
    if (ev.usable) ev.v = local_coordinates(fr, d.wcv[e]);
    ev.tie = fr.tie;
    ev.tie_slack = fr.tie_slack;
  }
  });
  });
  const FragileSteps chosen = steps_for(sc, o, precision);
  FragileVerification v;
  v.steps_source = o.steps ? "parameters" : (chosen.tolerant() ? "derived" : chosen.storage);
  std::vector<std::uint8_t> valid(ne);
  // The paper's primitives (an atan2 per edge) only where the paper's steps are read: with them, or when the
  // tolerant reading fails on most edges (11% of an extraction at 65k).
  bool have_paper_primitives = false;
  auto count_paper = [&](const FragileSteps& s, std::vector<std::uint8_t>* out) {
    if (!have_paper_primitives) {
      tbb::parallel_for(tbb::blocked_range<int>(0, ne, 2048), [&](const tbb::blocked_range<int>& range) {
        for (int e = range.begin(); e < range.end(); ++e) {
          const EdgeFrame f = frame(h, e, d.wcv[e]);
          edges[e].theta = f.theta;
          edges[e].ratio = f.ratio;
        }
      });
      have_paper_primitives = true;
    }
    const Tables t = make_tables(keys, M, s);
    int count = 0;
    for (int e = 0; e < ne; ++e) {
      const bool ok =
          read_paper(t, edges[e].theta, edges[e].ratio, ratio_range(edges[e].gr, s.ratio_bin)).valid;
      if (out) (*out)[e] = ok;
      count += ok;
    }
    return count;
  };
  if (!chosen.tolerant()) {
    count_paper(chosen, &valid);
    v.steps = chosen;
  } else {
    // The cell in this mesh's units: the lattice step times this mesh's unit length. A crop or an edit that
    // moves the median length changes it a little, and so does re-deriving a tolerance other than the
    // embedder's: when more than 2% of the edges fail, the scale is searched coarse to fine from 0.5 to 2
    // (edges near the origin first, whose cells tolerate more scale error). A scale is kept only if it reads
    // clearly more edges (1% of them, at least 10; 0.05%, at least 4, in the fine-only search), so that it
    // cannot re-roll a local edit's cells into validity.
    const Tables t = make_tables(keys, M, chosen);
    const Pattern p = residue_pattern(M);
    FragileSteps steps = chosen;
    double cell0 = steps.lattice_step * sc.unit;
    double dis = steps.rho * sc.unit;
    double scale = 1;
    int best = count_lattice(t, p, M, steps, cell0, dis, edges, INFINITY, cell0, &valid);
    v.candidates = 1;
    // Without saved steps, the tolerance class this mesh was marked with: every class is read on
    // at most 4096 edges spread over the mesh, strictly (in gr's own range only, no tie read both ways: the
    // slack that a large class's Dis gives would let a wrong key read anything). A wrong class or key reads
    // about 1 in M of them; the classes next to the right one read the edges near the lattice's origin too.
    // So the classes within 1% of the best sample count (at most 8, the best first) that read at least half
    // of the sample are read on all edges, and the one reading the most (the nearest to the derived one on a
    // tie) is kept if it reads clearly more than the derived one.
    if (!o.steps && best < ne) {
      std::vector<EdgeView> sample;
      const int stride = std::max(1, ne / 4096);
      for (int e = 0; e < ne; e += stride) sample.push_back(edges[e]);
      const int derived = steps.tolerance_class;
      std::vector<std::pair<int, int>> counts;  // (sample count, class)
      for (int k = kLowestClass; k <= kHighestClass; ++k) {
        if (k % 64 == 0) progress.check();
        const FragileSteps sk = lattice_steps(class_rho(k));
        const double cell_k = sk.lattice_step * sc.unit;
        counts.emplace_back(
            count_lattice(t, p, M, sk, cell_k, sk.rho * sc.unit, sample, INFINITY, cell_k, nullptr, true), k);
        ++v.candidates;
      }
      std::stable_sort(counts.begin(), counts.end(), [&](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : std::abs(a.second - derived) < std::abs(b.second - derived);
      });
      const int sample_best = counts.front().first;
      const int near_best = sample_best - std::max(2, static_cast<int>(sample.size()) / 100);
      int best_class = derived;
      for (size_t i = 0; i < counts.size() && i < 8 && counts[i].first >= near_best; ++i) {
        const int k = counts[i].second;
        if (k == derived || 2 * counts[i].first < static_cast<int>(sample.size())) continue;
        progress.check();
        FragileSteps sk = lattice_steps(class_rho(k));
        sk.tolerance = sk.rho * sc.unit;
        sk.tolerance_class = k;
        sk.storage = "class";
        const double cell_k = sk.lattice_step * sc.unit;
        std::vector<std::uint8_t> valid_k(ne);
        const int c = count_lattice(t, p, M, sk, cell_k, sk.rho * sc.unit, edges, INFINITY, cell_k, &valid_k);
        ++v.candidates;
        const int class_margin = best_class == derived ? std::max(4, ne / 2000) : 0;
        if (c > best + class_margin) {
          best = c;
          best_class = k;
          steps = sk;
          cell0 = cell_k;
          dis = sk.rho * sc.unit;
          valid = std::move(valid_k);
          v.steps_source = "class";
        }
      }
    }
    // A few failing edges (a local edit that also moved the median a little) get only the fine stage around
    // 1, with a smaller margin.
    const bool wide = best < ne - std::max(1, ne / 50);
    const int margin = wide ? std::max(10, ne / 100) : std::max(4, ne / 2000);
    if (best < ne) {
      // Stages: (edges within this many cells of the origin, half-width of the window, step).
      struct Stage {
        double limit, half, step;
      };
      const Stage stages[] = {{8, 0, 0.01}, {64, 0.04, 0.001}, {INFINITY, 0.006, 5e-5}};
      double centre = 1;
      for (const Stage& st : stages) {
        if (!wide && st.limit < INFINITY) continue;
        const double lo = st.half > 0 ? centre - st.half : 0.5, hi = st.half > 0 ? centre + st.half : 2.0;
        // The subset's count has a plateau around the true scale (its cells tolerate the error), noisy at the
        // top: the coarse stages take the middle of the scales within 10% of the best count, the last the
        // best.
        std::vector<std::pair<double, int>> counts;
        int stage_best = -1;
        for (int k = 0; lo + k * st.step <= hi + 1e-12; ++k) {
          const double f = lo + k * st.step;
          progress.check();
          const int c =
              count_lattice(t, p, M, steps, cell0 * f, dis * f, edges, st.limit, cell0 * centre, nullptr);
          ++v.candidates;
          counts.emplace_back(f, c);
          if (c > stage_best) {
            stage_best = c;
            if (st.limit == INFINITY) centre = f;
          }
        }
        if (st.limit < INFINITY) {
          std::vector<double> plateau;
          for (const auto& [f, c] : counts)
            if (c >= 0.9 * stage_best) plateau.push_back(f);
          centre = plateau[plateau.size() / 2];
        }
      }
      progress.check();
      const int full =
          count_lattice(t, p, M, steps, cell0 * centre, dis * centre, edges, INFINITY, cell0, nullptr);
      if (full > best + margin) {
        best = full;
        scale = centre;
      }
    }
    if (scale != 1) count_lattice(t, p, M, steps, cell0 * scale, dis * scale, edges, INFINITY, cell0, &valid);
    v.steps = steps;
    v.scale = scale;
    // Without saved parameters a mark made with the paper's steps (--paper, --storage exact) reads too.
    if (!o.steps && best < 0.9 * ne) {
      std::vector<std::uint8_t> paper_valid(ne);
      const FragileSteps ps = paper_steps(o);
      ++v.candidates;
      if (count_paper(ps, &paper_valid) > best) {
        valid = paper_valid;
        v.steps = ps;
        v.scale = 1;
      }
    }
  }
  v.edge_valid = valid;
  for (int e = 0; e < ne; ++e) (v.edge_valid[e] ? v.valid_edges : v.invalid_edges)++;
  v.found = ne > 0 && static_cast<long long>(v.valid_edges) * M >= 2LL * ne;
  // Even vertices: invalid if any incident level-1 edge is; odd vertices: if either even neighbour is.
  std::vector<std::uint8_t> coarse_valid(h.levels[1].points.size(), 1);
  for (int e = 0; e < ne; ++e)
    if (!v.edge_valid[e]) coarse_valid[d.edges[e][0]] = coarse_valid[d.edges[e][1]] = 0;
  v.vertex_valid.assign(h.levels[0].points.size(), 1);
  for (size_t i = 0; i < d.even.size(); ++i) v.vertex_valid[d.even[i]] = coarse_valid[i];
  for (int e = 0; e < ne; ++e)
    v.vertex_valid[d.odd[e]] = coarse_valid[d.edges[e][0]] && coarse_valid[d.edges[e][1]];
  for (size_t i = 0; i < v.vertex_valid.size(); ++i) {
    if (v.vertex_valid[i])
      ++v.valid_vertices;
    else {
      ++v.invalid_vertices;
      v.invalid_vertex_ids.push_back(static_cast<int>(i));
    }
  }
  return v;
}

FragileVertexReason explain_fragile_vertex(const Hierarchy& h, const FragileVerification& v, int vertex) {
  FragileVertexReason r;
  if (vertex < 0 || vertex >= static_cast<int>(v.vertex_valid.size()))
    throw ParameterError("vertex " + std::to_string(vertex) + " is out of range (" +
                         std::to_string(v.vertex_valid.size()) + " vertices)");
  r.valid = v.vertex_valid[vertex] != 0;
  r.lost = v.partial && !v.vertex_lost.empty() && v.vertex_lost[vertex];
  if (r.lost) {
    r.text = "structure lost: the vertex is in no intact 1-to-4 group, so it could not be authenticated";
    return r;
  }
  const bool usable = !v.partial && h.num_levels() >= 1 && h.details[1].edges.size() == v.edge_valid.size() &&
                      h.levels[0].points.size() == v.vertex_valid.size();
  if (!usable) {
    r.text = r.valid ? "valid (partial analysis: the deciding edges are those of the intact part)"
                     : "invalid (partial analysis: a level-1 edge of the intact part around it reads another symbol)";
    return r;
  }
  const DetailLevel& d = h.details[1];
  // The level-1 vertices whose incident edges decide: the vertex itself if even, both ends of its edge if odd.
  std::vector<int> ends;
  for (size_t c = 0; c < d.even.size(); ++c)
    if (d.even[c] == vertex) ends.push_back(static_cast<int>(c));
  int odd_edge = -1;
  if (ends.empty())
    for (size_t e = 0; e < d.odd.size(); ++e)
      if (d.odd[e] == vertex) {
        odd_edge = static_cast<int>(e);
        ends = {d.edges[e][0], d.edges[e][1]};
        break;
      }
  for (size_t e = 0; e < d.edges.size(); ++e) {
    const bool touches = std::find(ends.begin(), ends.end(), d.edges[e][0]) != ends.end() ||
                         std::find(ends.begin(), ends.end(), d.edges[e][1]) != ends.end();
    if (!touches) continue;
    ++r.deciding_edges;
    if (!v.edge_valid[e]) r.failing_edges.push_back({d.even[d.edges[e][0]], d.even[d.edges[e][1]]});
  }
  auto edge_list = [&] {
    std::string t;
    for (size_t i = 0; i < r.failing_edges.size() && i < 6; ++i)
      t += (i ? ", " : "") + std::to_string(r.failing_edges[i][0]) + "-" + std::to_string(r.failing_edges[i][1]);
    if (r.failing_edges.size() > 6) t += ", ...";
    return t;
  };
  const std::string where = odd_edge >= 0 ? "the level-1 edges at the ends (" + std::to_string(d.even[ends[0]]) + ", " +
                                                std::to_string(d.even[ends[1]]) + ") of the edge whose odd point it is"
                                          : "the level-1 edges around it";
  if (r.failing_edges.empty())
    r.text = "valid: all " + std::to_string(r.deciding_edges) + " of " + where + " read the symbol their key expects";
  else
    r.text = "invalid: " + std::to_string(r.failing_edges.size()) + " of the " + std::to_string(r.deciding_edges) + " " +
             where.substr(4) + " read another symbol than their key expects (edges " + edge_list() + ")";
  return r;
}

}  // namespace hwm
