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
