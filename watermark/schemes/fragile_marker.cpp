// The fragile marker (fragile.h, Section VI): each level-1 WCV moved into the cell of its symbol, in the paper's
// scheme or on the tolerant lattice, with the guarantees an edge keeps or loses.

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

namespace hwm {

using namespace fragile_detail;

namespace {

struct RowSolver {
  int M = 1, period = 1, step_j = 0;
  std::vector<int> first_t;  // by (want - r0) mod M: the least t >= 0, or -1
  RowSolver() = default;
  RowSolver(const ResiduePattern& p, int symbols) : M(symbols), first_t(symbols, -1) {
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

// The search for an edge's codeword on the tolerant lattice: v the WCV in cells of the edge's frame, `base` the
// cell it falls in, `want` the residue its symbol needs. The nearest admissible codeword (its norm within the
// turn budget) and the nearest of any are kept, the first of equally near ones in the scan's order.
struct LatticeSearch {
  const ResiduePattern& pattern;
  const RowSolver& row;
  int M;
  double cell, turn;  // the cell's size and the frame's turn per unit length
  std::array<double, 3> v;
  const std::array<double, 3>& dith;
  int want;
  long long base[3];
  double best = INFINITY, best_any = INFINITY;
  std::array<double, 3> pick{}, pick_any{};

  double distance2(const std::array<double, 3>& u) const {
    return (u[0] - v[0]) * (u[0] - v[0]) + (u[1] - v[1]) * (u[1] - v[1]) + (u[2] - v[2]) * (u[2] - v[2]);
  }
  bool admissible(const std::array<double, 3>& u) const {
    const double cn = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * cell;
    return cn * turn <= kTurnBudget;
  }

  // The box of the given radius is scanned in a fixed order. Two prunings leave the choice as a full scan
  // makes it. A row is skipped when its distance so far exceeds `bound`, the distance of an admissible
  // codeword known beforehand, or reaches the best found so far (a sum of squares never falls below its
  // partial sums, in floating point too). Along a row the residue steps by b mod M, so the cells carrying the
  // wanted residue are found by solving the congruence.
  void scan(long long radius, double bound) {
    for (long long di = -radius; di <= radius; ++di) {
      const long long i = base[0] + di;
      const double dx = i + dith[0] - v[0], dx2 = dx * dx;
      if (dx2 > bound || dx2 >= best) continue;
      int r0 = residue(pattern, M, i, base[1] - radius, base[2] - radius);
      for (long long dj = -radius; dj <= radius; ++dj, r0 = row.next_row(r0)) {
        const long long j = base[1] + dj;
        const double dy = j + dith[1] - v[1], dxy2 = dx2 + dy * dy;
        if (dxy2 > bound || dxy2 >= best) continue;
        const int t0 = row.first(r0, want);
        if (t0 < 0) continue;
        for (long long t = t0; t <= 2 * radius; t += row.period) {
          const long long k = base[2] - radius + t;
          const std::array<double, 3> u = {i + dith[0], j + dith[1], k + dith[2]};
          const double d2 = distance2(u);
          if (d2 < best_any) {
            best_any = d2;
            pick_any = u;
          }
          if (d2 < best && admissible(u)) {
            best = d2;
            pick = u;
          }
        }
      }
    }
  }

  // The nearest admissible codeword of the box of radius 1 or 2, the first of equally near ones in the scan's
  // (lexicographic) order: the scan's pick there (its prunings never drop a nearer codeword). The cells
  // carrying the wanted residue (`cells`, offsets from the base cell) are looked up, not scanned.
  void nearest_in_box(int radius, const std::array<int, 3>* cells, int count) {
    best = INFINITY;
    for (int c = 0; c < count; ++c) {
      const std::array<int, 3>& o = cells[c];
      if (std::abs(o[0]) > radius || std::abs(o[1]) > radius || std::abs(o[2]) > radius) continue;
      const long long i = base[0] + o[0], j = base[1] + o[1], k = base[2] + o[2];
      const std::array<double, 3> u = {i + dith[0], j + dith[1], k + dith[2]};
      const double d2 = distance2(u);
      if (d2 < best && admissible(u)) {
        best = d2;
        pick = u;
      }
    }
  }

  // A lower bound on the squared distance of every codeword outside the box of radius `reach` - 1. Outside
  // the box of radius R some coordinate is R + 1 cells from the base cell, whose centre is within half a cell
  // of v: at least R + 1 - f_c away, f_c that coordinate's offset from the base cell's centre. Coordinates
  // beyond 2^20 cells (`near` false) get no bound.
  double outside(double reach, bool near) const {
    if (!near) return -HUGE_VAL;
    double lo = INFINITY;
    for (int k = 0; k < 3; ++k) {
      const double g = reach - std::abs(static_cast<double>(base[k]) + dith[k] - v[k]);
      lo = std::min(lo, g * g);
    }
    return lo - 1e-6;
  }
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
    std::vector<EdgeMove> target(ne);
    const Hierarchy& ch = h;
    tbb::parallel_for(tbb::blocked_range<int>(0, ne, 2048), [&](const tbb::blocked_range<int>& r) {
      for (int e = r.begin(); e < r.end(); ++e) {
        range_[e] = ratio_range(geometric_ratio(ch, e), steps_.ratio_bin);
        target[e] = steps_.tolerant() ? embed_lattice(ch, e, local_frame(ch, e, perimeters)) : embed_paper(ch, e);
      }
    });
    tbb::parallel_for(tbb::blocked_range<int>(0, ne, 4096), [&](const tbb::blocked_range<int>& r) {
      for (int e = r.begin(); e < r.end(); ++e) {
        EdgeMove& t = target[e];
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
    SymbolReading r;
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
  struct EdgeMove {
    Vec3 wcv{};
    bool apply = false, unguaranteed = false;
    // Local coordinates of 2^20 cells or more, or no codeword found: reads_back_exactly() makes no promise.
    bool far = false;
  };
  // Eqs. (4) to (6): theta to its nearest codeword (symbol s), r to the nearest codeword carrying s.
  EdgeMove embed_paper(const Hierarchy& h, int e) {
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
  EdgeMove embed_lattice(const Hierarchy& h, int e, const LocalFrame& fr) {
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
    LatticeSearch q{pattern_, row_, M, cell_, fr.turn, v, tables_.dither_cell[entry], want, {}};
    for (int k = 0; k < 3; ++k) q.base[k] = static_cast<long long>(std::floor(v[k] - q.dith[k] + 0.5));
    const auto wcv_at = [&](const std::array<double, 3>& u) { return (fr.t * u[0] + fr.b * u[1] + fr.n * u[2]) * cell_; };
    // The 3x3x3 box gives the bound (usually an admissible codeword within it). A box's admissible best is the
    // radius-3 scan's answer too when every codeword outside the box lies farther (on the 65k bunny 54% of the
    // edges stop at radius 1, 45% at radius 2): the ties within the box are broken in the same lexicographic
    // order by both scans, so the pick is the same codeword. Otherwise the boxes of radius 3, 6, 12, ... are
    // scanned until a codeword is found, as the search always did.
    const int delta = (want - residue(pattern_, M, q.base[0], q.base[1], q.base[2]) + M) % M;
    const std::array<int, 3>* cells = box_cells_.data() + box_first_[delta];
    const int count = box_first_[delta + 1] - box_first_[delta];
    q.nearest_in_box(1, cells, count);
    const double bound = q.best;
    if (q.best < q.outside(2, near)) return {wcv_at(q.pick), true, false};
    q.nearest_in_box(2, cells, count);
    if (q.best < q.outside(3, near)) return {wcv_at(q.pick), true, false};
    q.best = q.best_any = INFINITY;  // the larger boxes go on from the radius-3 scan's best
    for (long long radius = 3; !std::isfinite(q.best_any) || (radius == 3 && !std::isfinite(q.best)); radius *= 2) {
      q.scan(radius, radius == 3 ? bound : INFINITY);
      if (radius > 1024) break;
    }
    const bool unguaranteed = !std::isfinite(q.best);
    if (unguaranteed) q.pick = q.pick_any;
    const bool far = !near || !std::isfinite(unguaranteed ? q.best_any : q.best);
    return {wcv_at(q.pick), true, unguaranteed, far};
  }

  FragileSteps steps_;
  Tables tables_;
  ResiduePattern pattern_;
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


}  // namespace

std::unique_ptr<LevelMarker> make_fragile_marker(const Hierarchy& h, const Keys& keys, const FragileOptions& o,
                                                 int precision, FragileSteps& steps, const LevelOneFaceLists* stars) {
  if (h.num_levels() < 1) throw NotSemiregularError("the fragile mark needs at least one subdivision level");
  check_options(o);
  std::optional<LevelOneScale> sc;
  std::vector<double> ll, perimeters;
  if (!o.steps && !o.paper) ll = local_lengths(h, &perimeters, stars && !stars->first.empty() ? stars : nullptr);
  if (!o.steps && !o.paper) sc = level_one_scale(h, ll);
  steps = resolve_steps(sc ? *sc : LevelOneScale{}, o, precision);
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


}  // namespace hwm
