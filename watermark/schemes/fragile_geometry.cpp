// The fragile mark's geometry (fragile.h): the keyed tables, the edge frames and the local lengths of level 1,
// the lattice pattern and the reading of a WCV in the paper's scheme and in the tolerant one.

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

#include "schemes/fragile_internal.h"

namespace hwm::fragile_detail {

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
LevelOneFaceLists level_one_stars(const Hierarchy& h) {
  const Level& l = h.levels[1];
  const size_t nv = l.points.size();
  LevelOneFaceLists s;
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
std::vector<double> local_lengths(const Hierarchy& h, std::vector<double>* perimeters,
                                  const LevelOneFaceLists* stars) {
  const Level& l = h.levels[1];
  const DetailLevel& d = h.details[1];
  const size_t ne = d.edges.size();
  std::vector<double> out(ne);
  std::vector<double> perimeter(l.faces.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, l.faces.size(), 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t f = r.begin(); f < r.end(); ++f) perimeter[f] = face_perimeter(l, l.faces[f]);
  });
  LevelOneFaceLists built;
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

// `perimeters`, when given, holds every level-1 face's face_perimeter (the same values, computed once).
LocalFrame local_frame(const Hierarchy& h, int e, const std::vector<double>* perimeters) {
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
    const Vec3 nf = face_normal(l.points, t);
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

ResiduePattern residue_pattern(int M) {
  ResiduePattern best;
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

int residue(const ResiduePattern& p, int M, long long i, long long j, long long k) {
  const long long r = (i + p.a * j + p.b * k) % M;
  return static_cast<int>(r < 0 ? r + M : r);
}

// Coordinates of c in the local frame.
std::array<double, 3> local_coordinates(const LocalFrame& f, const Vec3& c) {
  return {dot(c, f.t), dot(c, f.b), dot(c, f.n)};
}

// The paper's scheme: theta's symbol must equal r's, both with the dithers of value range `range`.
SymbolReading read_paper(const Tables& t, double theta, double ratio, long long range) {
  ScalarCosta qt = t.theta, qr = t.r;
  qt.dither = t.dither_theta[table_entry(t.scramble_theta, range)];
  qr.dither = t.dither_r[table_entry(t.scramble_r, range)];
  const int st = t.map_theta[qt.symbol_of(theta)], sr = t.map_r[qr.symbol_of(ratio)];
  return {st == sr, sr};
}

// The tolerant scheme: the symbol of the lattice cell holding v (in cells) must be the one expected in
// `range`, and v must lie within the edge's own error bound of the cell's centre, the codeword u that the
// embedder put there: moves of up to Dis change c by 2 Dis and turn the frame by turn Dis per unit
// of |c|, so v is at most kSafety (2 + |u| cell turn) Dis from u, Euclidean. `cell_turn` is the cell times
// the frame's turn (LocalFrame::turn); where the bound reaches half a cell (the codeword of an unguaranteed
// edge, |c| turn > kTurnBudget), the whole cell reads as before.
SymbolReading read_lattice(const Tables& t, const ResiduePattern& p, int M, const std::array<double, 3>& v,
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

}  // namespace hwm::fragile_detail
