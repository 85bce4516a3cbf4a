// embed_watermarks (schemes/hierarchical.h): the paper's order, coarsest level first. The checks, then the
// fragile steps' check beside the robust plan, then level by level from J down to 1 a mark (robust at J,
// high-capacity at H, fragile at 1) and the synthesis of the next finer level, each new point made to read its
// mark back from what will be stored; then the structure checked unchanged, and the WCVs and displacement
// fields worked out beside the caller's use of the final points.
#include "schemes/hierarchical.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>

#include "core/digits.h"
#include "core/error.h"
#include "core/parallel.h"
#include "schemes/parameters.h"
#include "schemes/precision_grid.h"

namespace hwm {

namespace {

// Displacement of the input's vertices caused by WCV changes at one level: synthesis is linear, so the
// change propagates from a zero base through midpoint prediction.
// `anchored`: the marker turned the finer WCVs so that the finer points stay (the coded high-capacity mark):
// only its own odd points move.
std::vector<double> displacement_field(const Hierarchy& h, int level, const std::vector<std::pair<int, Vec3>>& deltas,
                                       bool anchored = false) {
  std::vector<Vec3> cur(h.levels[level].points.size());
  std::vector<Vec3> fine;
  for (int j = level; j >= 1; --j) {
    const DetailLevel& d = h.details[j];
    fine.assign(h.levels[j - 1].points.size(), Vec3{});
    for (size_t i = 0; i < d.even.size(); ++i) fine[d.even[i]] = cur[i];
    if (!(anchored && j < level))
      for (size_t e = 0; e < d.edges.size(); ++e) fine[d.odd[e]] = midpoint(cur[d.edges[e][0]], cur[d.edges[e][1]]);
    if (j == level)
      for (const auto& [e, dc] : deltas) fine[d.odd[e]] += dc;
    cur.swap(fine);
  }
  std::vector<double> out(cur.size());
  for (size_t i = 0; i < cur.size(); ++i) out[i] = norm(cur[i]);
  return out;
}

Displacement summarize(const std::vector<double>& f) {
  Displacement d;
  if (f.empty()) return d;
  double sum = 0;
  for (double x : f) {
    d.max = std::max(d.max, x);
    sum += x;
  }
  d.mean = sum / static_cast<double>(f.size());
  return d;
}

// What is refused before any work: parameters out of range, nothing to embed, no level, or the robust and the
// fragile mark on one level.
void check_request(const Hierarchy& h, const EmbedRequest& req, const WatermarkParams& params) {
  validate_parameters(params);
  if (!req.robust && !req.high_capacity && !req.fragile)
    throw ParameterError("nothing to embed: ask for at least one of the robust, high-capacity and fragile marks");
  const int J = h.num_levels();
  if (J < 1) throw NotSemiregularError("not semiregular: " + h.stop_reason);
  if (req.robust && req.fragile && J == 1) throw ParameterError(robust_fragile_clash());
}

// One embedding in progress: the markers made so far and the report.
class Embedding {
 public:
  Embedding(Hierarchy& h, const EmbedRequest& req, const Keys& keys, const WatermarkParams& params, Progress& progress)
      : h_(h), req_(req), keys_(keys), params_(params), progress_(progress), J_(h.num_levels()) {
    rep_.levels = J_;
  }

  // Every point of the base mesh is final from the start; the high-capacity level is resolved; the fragile
  // steps' check (before any work) and the robust plan (which builds the smoothed primitive from the
  // connectivity) read the hierarchy only: both at once, their errors raised in this order, beside the copy
  // of level 0 as analysed (for the total field).
  void prepare() {
    if (digits() > 0)
      for (Vec3& p : h_.levels[J_].points) p = round_to_digits(p, digits());
    if (req_.high_capacity) hc_level_ = resolve_hc_level(h_, params_.hc);
    run_beside([&] { original_ = h_.levels[0].points; },
               [&] {
                 if (req_.fragile) fragile_steps(h_, params_.fragile, digits(), &level1_stars_);
               },
               [&] { plan_robust_mark(); });
  }

  // One level's mark (if any) and synthesis, from level j to level j - 1.
  void mark_level(int j) {
    progress_.update(static_cast<double>(J_ - j) / J_);
    LevelMarker* marker = make_marker(j);
    if (marker) marker->embed(h_);
    if (marker && marker == fragile_.get()) {
      rep_.fragile_unguaranteed = fragile_unguaranteed_edges(*marker);
      rep_.fragile_unmarked = fragile_unmarked_edges(*marker);
    }
    h_.synthesize_step(j);
    store_level(j, marker);
  }

  // Levels J to 2 beside the caller's work, if any, then level 1.
  void mark_all_levels(const std::function<void()>& meanwhile) {
    const auto coarser = [&] {
      for (int j = J_; j >= 2; --j) mark_level(j);
    };
    if (meanwhile) run_beside(coarser, meanwhile);
    else coarser();
    mark_level(1);
    progress_.update(1.0);
  }

  // Without an extraordinary vertex (all valences regular, as on a torus knot) each level's decomposition is
  // chosen from the WCV energies, which the marks change. Check that the marked mesh decomposes as the
  // original did; otherwise an extractor would read another structure and silently get wrong bits.
  void check_structure_unchanged() const {
    bool pinned = true;
    for (int j = 1; j <= J_; ++j) pinned = pinned && !std::isfinite(h_.choice_gap[j]);
    if (pinned) return;
    Mesh marked;
    marked.points = h_.levels[0].points;
    marked.faces = h_.levels[0].faces;
    AnalysisOptions ao;
    ao.max_levels = J_;
    const Hierarchy again = analyze(marked, ao);
    auto sorted_points = [](std::vector<Vec3> p) {
      std::sort(p.begin(), p.end(), [](const Vec3& a, const Vec3& b) {
        return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
      });
      return p;
    };
    for (int j = 1; j <= J_; ++j)
      if (again.num_levels() < j || sorted_points(again.levels[j].points) != sorted_points(h_.levels[j].points))
        throw ParameterError("the marks change which decomposition the analysis picks at level " + std::to_string(j) +
                             " (the mesh has no extraordinary vertex, so its structure is chosen from the WCVs): an "
                             "extractor would not find them; use --max-levels " + std::to_string(j - 1) +
                             " or weaker marks (a larger epsilon_rob)");
  }

  // The caller's use of the final points (with both cores), then what it leaves to do beside the rest,
  // which is independent: the WCVs made consistent with the final points (as an extractor would compute
  // them), and the four fields (each on one thread, in its own order: the robust and high-capacity ones,
  // which spread from coarse levels, beside the fragile and total ones). The caller sees the report as it
  // stands before them; its remaining work reads only the connectivity and level 0's points, which nothing
  // here writes.
  EmbedReport finish(const MarkedCallback& marked) {
    const std::function<void()> beside = marked ? marked(h_, rep_) : std::function<void()>{};
    run_beside(
        [&] {
          if (beside) beside();
        },
        [&] { make_wcvs_consistent(); },
        [&] {
          if (!robust_) return;
          rep_.robust_field = displacement_field(h_, robust_->level(), robust_->deltas());
          rep_.robust_displacement = summarize(rep_.robust_field);
        },
        [&] {
          if (!hc_) return;
          rep_.hc_field = displacement_field(h_, hc_->level(), hc_->deltas(),
                                             params_.hc.scheme == HighCapacityOptions::Scheme::kCoded);
          rep_.hc_displacement = summarize(rep_.hc_field);
        },
        [&] {
          if (fragile_) {
            rep_.fragile_field = displacement_field(h_, 1, fragile_->deltas());
            rep_.fragile_displacement = summarize(rep_.fragile_field);
          }
          rep_.total_field.resize(original_.size());
          for (size_t i = 0; i < original_.size(); ++i) rep_.total_field[i] = norm(h_.levels[0].points[i] - original_[i]);
          rep_.total_displacement = summarize(rep_.total_field);
        });
    return std::move(rep_);
  }

 private:
  int digits() const { return params_.precision; }

  void plan_robust_mark() {
    if (!req_.robust) return;
    RobustOptions ro = params_.robust;
    ro.framed = req_.robust_framed;
    robust_plan_ = plan_robust(h_, static_cast<int>(req_.robust->size()), keys_, ro);
    if (req_.robust_framed && robust_plan_->ecc == RobustOptions::Ecc::kNone)
      throw ParameterError("the robust frame of " + std::to_string(req_.robust->size()) + " bits needs a code with its "
                           "check to be found again, and level " + std::to_string(J_) + " (" +
                           std::to_string(robust_plan_->usable) + " usable edges) has room for none" +
                           (params_.robust.ecc == RobustOptions::Ecc::kNone ? " with --ecc none" : "") +
                           "; leave --max-levels out (embed chooses a level with room) or use a shorter payload");
  }

  // The marker of level j, if a mark lives there, with its part of the report.
  LevelMarker* make_marker(int j) {
    LevelMarker* marker = nullptr;
    if (j == J_ && req_.robust) {
      RobustPlan plan = std::move(*robust_plan_);
      rep_.robust_bits = plan.bits;
      rep_.robust_edges = plan.used;
      rep_.robust_repetitions = plan.repetitions;
      rep_.robust_delta = plan.delta;
      robust_ = make_robust_marker(std::move(plan), *req_.robust, params_.robust.alpha);
      marker = robust_.get();
    }
    if (j == hc_level_) {
      HighCapacityEmbedding hc;
      hc_ = make_hc_marker(h_, keys_, params_.hc, *req_.high_capacity, &hc);
      rep_.hc_level = hc.level;
      rep_.hc_group = hc.group;
      rep_.hc_capacity_bits = hc.capacity_bits;
      rep_.hc_used_bits = hc.used_bits;
      rep_.hc_groups_used = hc.groups_used;
      rep_.hc = hc;
      marker = hc_.get();
    }
    if (j == 1 && req_.fragile) {
      // Level 1's points are final now: the steps derive from them as a verifier will.
      fragile_ = make_fragile_marker(h_, keys_, params_.fragile, digits(), rep_.fragile_steps, &level1_stars_);
      marker = fragile_.get();
      rep_.fragile_edges = static_cast<int>(h_.details[1].edges.size());
    }
    return marker;
  }

  // The points of level j - 1 are now final: check (and with a precision, choose on the grid) each odd
  // point so that its mark reads back exactly from what will be written.
  // Each odd point is checked against level j's points and its own WCV only (keeps() reads no other fine
  // point), so the points are worked out in blocks at once; the count is a sum of integers.
  // Stored exactly, the points of a marker that reads back exactly need no check, and the others no rounding.
  void store_level(int j, LevelMarker* marker) {
    const int digits = this->digits();
    if (digits == 0 && (!marker || marker->reads_back_exactly())) return;
    const DetailLevel& d = h_.details[j];
    std::vector<Vec3>& fine = h_.levels[j - 1].points;
    const Hierarchy& ch = h_;
    rep_.unrepresentable += tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, d.edges.size(), 1024), 0,
        [&](const tbb::blocked_range<size_t>& range, int missed) {
          for (size_t e = range.begin(); e < range.end(); ++e) {
            Vec3& p = fine[d.odd[e]];
            if (marker && marker->marked(static_cast<int>(e))) {
              const auto ok = [&](const Vec3& q) { return marker->keeps(ch, static_cast<int>(e), q); };
              const std::optional<Vec3> s = snap_to_grid(p, digits, ok);
              if (s) p = *s;
              else {
                ++missed;
                if (digits > 0) p = round_to_digits(p, digits);
              }
            } else if (digits > 0) {
              p = round_to_digits(p, digits);
            }
          }
          return missed;
        },
        std::plus<int>());
  }

  void make_wcvs_consistent() {
    for (int j = 1; j <= J_; ++j) {
      DetailLevel& d = h_.details[j];
      for (size_t e = 0; e < d.edges.size(); ++e) {
        d.wcv[e] = h_.levels[j - 1].points[d.odd[e]] - predicted(h_, j, static_cast<int>(e));
        d.residual[e] = Vec3{};
      }
    }
  }

  Hierarchy& h_;
  const EmbedRequest& req_;
  const Keys& keys_;
  const WatermarkParams& params_;
  Progress& progress_;
  const int J_;
  EmbedReport rep_;
  std::vector<Vec3> original_;  // level 0 as analysed
  int hc_level_ = -1;
  std::optional<RobustPlan> robust_plan_;
  LevelOneFaceLists level1_stars_;  // the fragile check's face lists, for the marker's measurement of level 1
  std::unique_ptr<LevelMarker> robust_, hc_, fragile_;
};

}  // namespace

std::vector<std::string> embed_notes(const EmbedReport& r) {
  std::vector<std::string> n;
  if (r.fragile_unguaranteed > r.fragile_unmarked) {
    const int count = r.fragile_unguaranteed - r.fragile_unmarked;
    n.push_back(std::to_string(count) + " of " + std::to_string(r.fragile_edges) + " fragile edges (" +
                percent_text(static_cast<double>(count) / std::max(1, r.fragile_edges), 2) +
                ") keep the storage tolerance short of the worst case (a long WCV on a short or thin face, whose "
                "frame could turn more than its cell allows); none failed a storage test (docs/fragile.md)");
  }
  return n;
}

std::vector<std::string> embed_warnings(const EmbedReport& r) {
  std::vector<std::string> w;
  if (r.fragile_unmarked)
    w.push_back(std::to_string(r.fragile_unmarked) +
                " level-1 edges have no frame at this precision (an edge of zero length or faces of zero area: "
                "two close level-1 points stored as one); they carry no fragile mark and will read invalid with "
                "the vertices around them; a higher --precision keeps them");
  if (r.unrepresentable)
    w.push_back(std::to_string(r.unrepresentable) + " points could not keep their mark at this precision");
  if (r.hc_level > 0 && r.hc.scheme == HighCapacityOptions::Scheme::kCoded && !r.hc.target_met)
    w.push_back("the high-capacity payload (" + std::to_string(r.hc_used_bits / 8) + " bytes) is too long to survive " +
                std::to_string(r.hc.target_bits) + "-bit quantisation: at the largest step it survives " +
                (r.hc.survives.quantize_bits > 0 ? std::to_string(r.hc.survives.quantize_bits) + "-bit quantisation"
                                                 : std::string("no quantisation")) +
                "; a shorter text survives more (hwm info shows the trade-off, docs/high_capacity.md)");
  return w;
}

EmbedReport embed_watermarks(Hierarchy& h, const EmbedRequest& req, const Keys& keys, const WatermarkParams& params,
                             Progress& progress, const MarkedCallback& marked, const std::function<void()>& meanwhile) {
  check_request(h, req, params);
  Embedding embedding(h, req, keys, params, progress);
  embedding.prepare();
  embedding.mark_all_levels(meanwhile);
  embedding.check_structure_unchanged();
  return embedding.finish(marked);
}

}  // namespace hwm
