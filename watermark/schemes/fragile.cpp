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

#include "schemes/fragile_internal.h"

namespace hwm {

using namespace fragile_detail;

namespace {

// One verification of the fragile mark (Section VI-B): the level-1 edges measured once, read with the steps
// the parameters give or derive (the paper's, or a tolerant lattice searched for its class and scale), then
// the per-edge verdicts spread to the vertices.
class FragileReader {
 public:
  FragileReader(const Hierarchy& h, const Keys& keys, const FragileOptions& o, const Progress& progress)
      : h_(h), keys_(keys), o_(o), progress_(progress), d_(h.details[1]), ne_(static_cast<int>(d_.edges.size())),
        M_(o.symbols), edges_(ne_), valid_(ne_) {}

  // Per-edge quantities that no step changes, and the level-1 sizes the steps derive from (measured once),
  // both at once.
  void measure() {
    tbb::parallel_invoke([&] { sc_ = level_one_scale(h_, local_lengths(h_)); }, [&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, ne_, 2048), [&](const tbb::blocked_range<int>& range) {
        for (int e = range.begin(); e < range.end(); ++e) {
          EdgeView& ev = edges_[e];
          ev.gr = geometric_ratio(h_, e);
          const LocalFrame fr = local_frame(h_, e);
          ev.length = fr.edge;  // |e|, as frame() measures it
          ev.usable = std::isfinite(fr.turn);
          ev.turn = fr.turn;
          if (ev.usable) ev.v = local_coordinates(fr, d_.wcv[e]);
          ev.tie = fr.tie;
          ev.tie_slack = fr.tie_slack;
        }
      });
    });
  }

  void read(int precision) {
    const FragileSteps chosen = resolve_steps(sc_, o_, precision);
    v_.steps_source = o_.steps ? "parameters" : (chosen.tolerant() ? "derived" : chosen.storage);
    if (!chosen.tolerant()) {
      count_paper(chosen, &valid_);
      v_.steps = chosen;
    } else {
      read_tolerant(chosen);
    }
  }

  // Even vertices: invalid if any incident level-1 edge is; odd vertices: if either even neighbour is.
  FragileVerification verdict() {
    FragileVerification& v = v_;
    v.edge_valid = valid_;
    for (int e = 0; e < ne_; ++e) (v.edge_valid[e] ? v.valid_edges : v.invalid_edges)++;
    v.found = ne_ > 0 && static_cast<long long>(v.valid_edges) * M_ >= 2LL * ne_;
    std::vector<std::uint8_t> coarse_valid(h_.levels[1].points.size(), 1);
    for (int e = 0; e < ne_; ++e)
      if (!v.edge_valid[e]) coarse_valid[d_.edges[e][0]] = coarse_valid[d_.edges[e][1]] = 0;
    v.vertex_valid.assign(h_.levels[0].points.size(), 1);
    for (size_t i = 0; i < d_.even.size(); ++i) v.vertex_valid[d_.even[i]] = coarse_valid[i];
    for (int e = 0; e < ne_; ++e) v.vertex_valid[d_.odd[e]] = coarse_valid[d_.edges[e][0]] && coarse_valid[d_.edges[e][1]];
    for (size_t i = 0; i < v.vertex_valid.size(); ++i) {
      if (v.vertex_valid[i])
        ++v.valid_vertices;
      else {
        ++v.invalid_vertices;
        v.invalid_vertex_ids.push_back(static_cast<int>(i));
      }
    }
    return std::move(v);
  }

 private:
  // The edges that read valid with the paper's steps `s`. The paper's primitives (an atan2 per edge) only
  // where the paper's steps are read: with them, or when the tolerant reading fails on most edges (11% of an
  // extraction at 65k).
  int count_paper(const FragileSteps& s, std::vector<std::uint8_t>* out) {
    if (!have_paper_primitives_) {
      tbb::parallel_for(tbb::blocked_range<int>(0, ne_, 2048), [&](const tbb::blocked_range<int>& range) {
        for (int e = range.begin(); e < range.end(); ++e) {
          const EdgeFrame f = frame(h_, e, d_.wcv[e]);
          edges_[e].theta = f.theta;
          edges_[e].ratio = f.ratio;
        }
      });
      have_paper_primitives_ = true;
    }
    const Tables t = make_tables(keys_, M_, s);
    int count = 0;
    for (int e = 0; e < ne_; ++e) {
      const bool ok = read_paper(t, edges_[e].theta, edges_[e].ratio, ratio_range(edges_[e].gr, s.ratio_bin)).valid;
      if (out) (*out)[e] = ok;
      count += ok;
    }
    return count;
  }

  // The cell in this mesh's units: the lattice step times this mesh's unit length. A crop or an edit that
  // moves the median length changes it a little, and so does re-deriving a tolerance other than the
  // embedder's: when more than 2% of the edges fail, the scale is searched coarse to fine from 0.5 to 2
  // (edges near the origin first, whose cells tolerate more scale error). A scale is kept only if it reads
  // clearly more edges (1% of them, at least 10; 0.05%, at least 4, in the fine-only search), so that it
  // cannot re-roll a local edit's cells into validity.
  void read_tolerant(const FragileSteps& chosen) {
    const Tables t = make_tables(keys_, M_, chosen);
    const ResiduePattern p = residue_pattern(M_);
    Lattice l{chosen, chosen.lattice_step * sc_.unit, chosen.rho * sc_.unit, 0};
    l.best = count_lattice(t, p, M_, l.steps, l.cell0, l.dis, edges_, INFINITY, l.cell0, &valid_);
    v_.candidates = 1;
    if (!o_.steps && l.best < ne_) search_class(t, p, l);
    const double scale = search_scale(t, p, l);
    if (scale != 1) count_lattice(t, p, M_, l.steps, l.cell0 * scale, l.dis * scale, edges_, INFINITY, l.cell0, &valid_);
    v_.steps = l.steps;
    v_.scale = scale;
    // Without saved parameters a mark made with the paper's steps (--paper, --storage exact) reads too.
    if (!o_.steps && l.best < 0.9 * ne_) {
      std::vector<std::uint8_t> paper_valid(ne_);
      const FragileSteps ps = paper_steps(o_);
      ++v_.candidates;
      if (count_paper(ps, &paper_valid) > l.best) {
        valid_ = paper_valid;
        v_.steps = ps;
        v_.scale = 1;
      }
    }
  }

  // The lattice read so far: its steps, cell and Dis in this mesh's units, and the edges it reads.
  struct Lattice {
    FragileSteps steps;
    double cell0, dis;
    int best;
  };

  // Without saved steps, the tolerance class this mesh was marked with: every class is read on at most 4096
  // edges spread over the mesh, strictly (in gr's own range only, no tie read both ways: the slack that a
  // large class's Dis gives would let a wrong key read anything). A wrong class or key reads about 1 in M of
  // them; the classes next to the right one read the edges near the lattice's origin too. So the classes
  // within 1% of the best sample count (at most 8, the best first) that read at least half of the sample are
  // read on all edges, and the one reading the most (the nearest to the derived one on a tie) is kept if it
  // reads clearly more than the derived one.
  void search_class(const Tables& t, const ResiduePattern& p, Lattice& l) {
    std::vector<EdgeView> sample;
    const int stride = std::max(1, ne_ / 4096);
    for (int e = 0; e < ne_; e += stride) sample.push_back(edges_[e]);
    const int derived = l.steps.tolerance_class;
    std::vector<std::pair<int, int>> counts;  // (sample count, class)
    for (int k = kLowestClass; k <= kHighestClass; ++k) {
      if (k % 64 == 0) progress_.check();
      const FragileSteps sk = lattice_steps(class_rho(k));
      const double cell_k = sk.lattice_step * sc_.unit;
      counts.emplace_back(count_lattice(t, p, M_, sk, cell_k, sk.rho * sc_.unit, sample, INFINITY, cell_k, nullptr, true), k);
      ++v_.candidates;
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
      progress_.check();
      FragileSteps sk = lattice_steps(class_rho(k));
      sk.tolerance = sk.rho * sc_.unit;
      sk.tolerance_class = k;
      sk.storage = "class";
      const double cell_k = sk.lattice_step * sc_.unit;
      std::vector<std::uint8_t> valid_k(ne_);
      const int c = count_lattice(t, p, M_, sk, cell_k, sk.rho * sc_.unit, edges_, INFINITY, cell_k, &valid_k);
      ++v_.candidates;
      const int class_margin = best_class == derived ? std::max(4, ne_ / 2000) : 0;
      if (c > l.best + class_margin) {
        l = {sk, cell_k, sk.rho * sc_.unit, c};
        best_class = k;
        valid_ = std::move(valid_k);
        v_.steps_source = "class";
      }
    }
  }

  // The scale of the cell, 1 unless another reads clearly more edges. A few failing edges (a local edit that
  // also moved the median a little) get only the fine stage around 1, with a smaller margin.
  double search_scale(const Tables& t, const ResiduePattern& p, Lattice& l) {
    const bool wide = l.best < ne_ - std::max(1, ne_ / 50);
    const int margin = wide ? std::max(10, ne_ / 100) : std::max(4, ne_ / 2000);
    if (l.best >= ne_) return 1;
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
      // top: the coarse stages take the middle of the scales within 10% of the best count, the last the best.
      std::vector<std::pair<double, int>> counts;
      int stage_best = -1;
      for (int k = 0; lo + k * st.step <= hi + 1e-12; ++k) {
        const double f = lo + k * st.step;
        progress_.check();
        const int c = count_lattice(t, p, M_, l.steps, l.cell0 * f, l.dis * f, edges_, st.limit, l.cell0 * centre, nullptr);
        ++v_.candidates;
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
    progress_.check();
    const int full = count_lattice(t, p, M_, l.steps, l.cell0 * centre, l.dis * centre, edges_, INFINITY, l.cell0, nullptr);
    if (full > l.best + margin) {
      l.best = full;
      return centre;
    }
    return 1;
  }

  const Hierarchy& h_;
  const Keys& keys_;
  const FragileOptions& o_;
  const Progress& progress_;
  const DetailLevel& d_;
  const int ne_, M_;
  LevelOneScale sc_;
  std::vector<EdgeView> edges_;
  bool have_paper_primitives_ = false;
  std::vector<std::uint8_t> valid_;
  FragileVerification v_;
};

}  // namespace

FragileVerification verify_fragile(const Hierarchy& h, const Keys& keys, const FragileOptions& o,
                                   int precision, const Progress& progress) {
  if (h.num_levels() < 1) throw NotSemiregularError("the fragile mark needs at least one subdivision level");
  check_options(o);
  FragileReader reader(h, keys, o, progress);
  reader.measure();
  reader.read(precision);
  return reader.verdict();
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
