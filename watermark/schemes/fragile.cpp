#include "schemes/fragile.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "core/error.h"
#include "schemes/edge_order.h"
#include "schemes/scalar_costa.h"

namespace hwm {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
// Lookup tables on gr_k: value ranges of width 1/512 (gr is about 0.58 on equilateral triangles), folded
// onto 1024 entries and scrambled by K_t_theta / K_t_r.
constexpr double kRatioBin = 1.0 / 512.0;
constexpr int kTableSize = 1024;

struct Tables {
  std::vector<int> map_theta, map_r_inverse;  // l -> symbol for theta; symbol -> l for r
  std::vector<int> map_r;                     // l -> symbol for r
  std::vector<int> scramble_theta, scramble_r;
  std::vector<double> dither_theta, dither_r;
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

int table_index(const std::vector<int>& scramble, double gr) {
  const double bin = std::floor(gr / kRatioBin);
  const long long b = bin < 0 ? 0 : (bin > 1e15 ? 0 : static_cast<long long>(bin));
  return scramble[static_cast<size_t>(b % kTableSize)];
}

struct EdgeFrame {
  Vec3 e_dir;  // unit edge direction, oriented so that c . e_dir >= 0
  Vec3 n_dir;  // unit vector perpendicular to e in the plane of c and e
  double len = 0, norm_c = 0, theta = 0, ratio = 0;
};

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

class FragileMarker : public LevelMarker {
 public:
  FragileMarker(const Hierarchy& h, const Keys& keys, const FragileOptions& o)
      : steps_(fragile_steps(h, o)), tables_(make_tables(keys, o.symbols, steps_)), o_(o) {
    const int ne = static_cast<int>(h.details[1].edges.size());
    symbol_.assign(ne, -1);
  }
  int level() const override { return 1; }
  bool marked(int) const override { return true; }
  void embed(Hierarchy& h) override {
    const int ne = static_cast<int>(h.details[1].edges.size());
    gr_.resize(ne);
    for (int e = 0; e < ne; ++e) {
      gr_[e] = geometric_ratio(h, e);
      const Vec3 c = h.details[1].wcv[e];
      const EdgeFrame f = frame(h, e, c);
      ScalarCosta qt = tables_.theta;
      qt.dither = tables_.dither_theta[table_index(tables_.scramble_theta, gr_[e])];
      const long long k = qt.nearest_index(f.theta);
      const int s = tables_.map_theta[k % o_.symbols];  // symbol kept by the theta quantisation
      symbol_[e] = s;
      const double theta_hat = f.theta + o_.alpha_theta * (qt.codeword(k) - f.theta);  // eq. (5)
      ScalarCosta qr = tables_.r;
      qr.dither = tables_.dither_r[table_index(tables_.scramble_r, gr_[e])];
      double u = qr.nearest_with_symbol(f.ratio, tables_.map_r_inverse[s]);  // eq. (6)
      if (!std::isfinite(u)) u = f.ratio;
      const double r_hat = f.ratio + o_.alpha_r * (u - f.ratio);
      const double t = theta_hat / kDeg;
      // Rotation in the plane of c and e to theta_hat, then the norm that gives r_hat.
      const Vec3 dir = f.e_dir * std::cos(t) + f.n_dir * std::sin(t);
      set(h, e, dir * (r_hat * f.len));
    }
  }
  // The embedded symbol must come back from both theta and r.
  bool keeps(const Hierarchy& h, int e, const Vec3& p) const override {
    const auto [st, sr] = symbols(h, e, wcv_for(h, 1, e, p), gr_[e]);
    return st == symbol_[e] && sr == symbol_[e];
  }

  bool edge_symbols_agree(const Hierarchy& h, int e, const Vec3& c, double gr) const {
    const auto [st, sr] = symbols(h, e, c, gr);
    return st == sr;
  }
  // (symbol read from theta, symbol read from r) for WCV c of edge e.
  std::pair<int, int> symbols(const Hierarchy& h, int e, const Vec3& c, double gr) const {
    const EdgeFrame f = frame(h, e, c);
    ScalarCosta qt = tables_.theta, qr = tables_.r;
    qt.dither = tables_.dither_theta[table_index(tables_.scramble_theta, gr)];
    qr.dither = tables_.dither_r[table_index(tables_.scramble_r, gr)];
    return {tables_.map_theta[qt.symbol_of(f.theta)], tables_.map_r[qr.symbol_of(f.ratio)]};
  }
  const FragileSteps& steps() const { return steps_; }

 private:
  FragileSteps steps_;
  Tables tables_;
  FragileOptions o_;
  std::vector<int> symbol_;
  std::vector<double> gr_;
};

}  // namespace

FragileSteps fragile_steps(const Hierarchy& h, const FragileOptions& o) {
  if (h.num_levels() < 1) throw NotSemiregularError("the fragile mark needs at least one subdivision level");
  if (o.symbols < 2 || o.symbols > 4096) throw ParameterError("M must be between 2 and 4096");
  if (!(o.alpha_theta > 0 && o.alpha_theta <= 1) || !(o.alpha_r > 0 && o.alpha_r <= 1))
    throw ParameterError("alpha_theta and alpha_r must be in (0, 1]");
  FragileSteps s{o.delta_theta, o.delta_r};
  if (o.tolerance > 0) {
    const DetailLevel& d = h.details[1];
    std::vector<double> cn(d.wcv.size());
    double min_len = INFINITY;
    for (size_t e = 0; e < d.wcv.size(); ++e) {
      cn[e] = norm(d.wcv[e]);
      min_len = std::min(min_len, norm(h.levels[1].points[d.edges[e][1]] - h.levels[1].points[d.edges[e][0]]));
    }
    std::nth_element(cn.begin(), cn.begin() + cn.size() / 2, cn.end());
    const double median_c = cn[cn.size() / 2];
    if (!(median_c > 0)) throw ParameterError("cannot derive Delta_theta: the level-1 WCVs are zero");
    s.delta_theta = o.tolerance * 2 * o.symbols / (o.alpha_theta * median_c) * kDeg;  // eq. (8), radians -> degrees
    s.delta_r = o.tolerance * 2 * o.symbols / (o.alpha_r * min_len);                    // eq. (9) with the factor M
  }
  if (!(s.delta_theta > 0 && s.delta_theta <= 90 * o.symbols)) throw ParameterError("Delta_theta out of range");
  if (!(s.delta_r > 0)) throw ParameterError("Delta_r must be positive");
  return s;
}

std::unique_ptr<LevelMarker> make_fragile_marker(const Hierarchy& h, const Keys& keys, const FragileOptions& o) {
  return std::make_unique<FragileMarker>(h, keys, o);
}

FragileVerification verify_fragile(const Hierarchy& h, const Keys& keys, const FragileOptions& o) {
  FragileVerification v;
  const FragileMarker m(h, keys, o);
  v.steps = m.steps();
  const DetailLevel& d = h.details[1];
  const int ne = static_cast<int>(d.edges.size());
  v.edge_valid.resize(ne);
  for (int e = 0; e < ne; ++e) {
    v.edge_valid[e] = m.edge_symbols_agree(h, e, d.wcv[e], geometric_ratio(h, e));
    (v.edge_valid[e] ? v.valid_edges : v.invalid_edges)++;
  }
  // Even vertices: invalid if any incident level-1 edge is; odd vertices: if either even neighbour is.
  std::vector<std::uint8_t> coarse_valid(h.levels[1].points.size(), 1);
  for (int e = 0; e < ne; ++e)
    if (!v.edge_valid[e]) coarse_valid[d.edges[e][0]] = coarse_valid[d.edges[e][1]] = 0;
  v.vertex_valid.assign(h.levels[0].points.size(), 1);
  for (size_t i = 0; i < d.even.size(); ++i) v.vertex_valid[d.even[i]] = coarse_valid[i];
  for (int e = 0; e < ne; ++e) v.vertex_valid[d.odd[e]] = coarse_valid[d.edges[e][0]] && coarse_valid[d.edges[e][1]];
  for (size_t i = 0; i < v.vertex_valid.size(); ++i) {
    if (v.vertex_valid[i]) ++v.valid_vertices;
    else {
      ++v.invalid_vertices;
      v.invalid_vertex_ids.push_back(static_cast<int>(i));
    }
  }
  return v;
}

}  // namespace hwm
