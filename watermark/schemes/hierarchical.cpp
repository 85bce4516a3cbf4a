#include "schemes/hierarchical.h"

#include "schemes/parameters.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <optional>

#include "core/error.h"
#include "schemes/precision_grid.h"
#include "wavelet/partial_analysis.h"

namespace hwm {

namespace {

// Displacement of the input's vertices caused by WCV changes at one level: synthesis is linear, so the
// change propagates from a zero base through midpoint prediction.
std::vector<double> displacement_field(const Hierarchy& h, int level, const std::vector<std::pair<int, Vec3>>& deltas) {
  std::vector<Vec3> cur(h.levels[level].points.size());
  std::vector<Vec3> fine;
  for (int j = level; j >= 1; --j) {
    const DetailLevel& d = h.details[j];
    fine.assign(h.levels[j - 1].points.size(), Vec3{});
    for (size_t i = 0; i < d.even.size(); ++i) fine[d.even[i]] = cur[i];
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

}  // namespace

std::vector<std::string> embed_warnings(const EmbedReport& r) {
  std::vector<std::string> w;
  if (r.fragile_unguaranteed > r.fragile_unmarked)
    w.push_back(std::to_string(r.fragile_unguaranteed - r.fragile_unmarked) + " of " +
                std::to_string(r.fragile_edges) +
                " fragile edges cannot keep the whole tolerance in the worst case (a long WCV on a short or thin "
                "face, whose frame could turn more than its cell allows; docs/fragile.md)");
  if (r.fragile_unmarked)
    w.push_back(std::to_string(r.fragile_unmarked) +
                " level-1 edges have no frame at this precision (an edge of zero length or faces of zero area: "
                "two close level-1 points stored as one); they carry no fragile mark and will read invalid with "
                "the vertices around them; a higher --precision keeps them");
  if (r.unrepresentable)
    w.push_back(std::to_string(r.unrepresentable) + " points could not keep their mark at this precision");
  return w;
}

EmbedReport embed_watermarks(Hierarchy& h, const EmbedRequest& req, const Keys& keys, const WatermarkParams& params,
                             Progress& progress, const MarkedCallback& marked, const std::function<void()>& meanwhile) {
  validate_parameters(params);
  if (!req.robust && !req.high_capacity && !req.fragile)
    throw ParameterError("nothing to embed: ask for at least one of the robust, high-capacity and fragile marks");
  const int J = h.num_levels();
  if (J < 1) throw NotSemiregularError("not semiregular: " + h.stop_reason);
  if (req.robust && req.fragile && J == 1)
    throw ParameterError(robust_fragile_clash());
  EmbedReport rep;
  rep.levels = J;
  std::vector<Vec3> original;  // level 0 as analysed, for the total field (copied beside the plans below)
  const int digits = params.precision;
  // Every point of the base mesh is final from the start.
  if (digits > 0)
    for (Vec3& p : h.levels[J].points) p = round_to_digits(p, digits);

  std::unique_ptr<LevelMarker> robust, hc, fragile;
  int hc_level = -1;
  if (req.high_capacity) hc_level = resolve_hc_level(h, params.hc);
  // The fragile steps' check (before any work) and the robust plan (which builds the smoothed primitive from
  // the connectivity) read the hierarchy only: both at once, their errors raised in this order.
  std::optional<RobustPlan> robust_plan;
  LevelOneStars level1_stars;  // the check's face lists, for the marker's measurement of level 1
  {
    std::exception_ptr fragile_error, robust_error;
    tbb::parallel_invoke(
        [&] { original = h.levels[0].points; },
        [&] {
          try {
            if (req.fragile) fragile_steps(h, params.fragile, digits, &level1_stars);
          } catch (...) {
            fragile_error = std::current_exception();
          }
        },
        [&] {
          try {
            RobustOptions ro = params.robust;
            ro.framed = req.robust_framed;
            if (req.robust) robust_plan = plan_robust(h, static_cast<int>(req.robust->size()), keys, ro);
            if (robust_plan && req.robust_framed && robust_plan->ecc == RobustOptions::Ecc::kNone)
              throw ParameterError(
                  "the robust frame of " + std::to_string(req.robust->size()) + " bits needs a code with its check "
                  "to be found again, and level " + std::to_string(J) + " (" +
                  std::to_string(robust_plan->usable) + " usable edges) has room for none" +
                  (params.robust.ecc == RobustOptions::Ecc::kNone ? " with --ecc none" : "") +
                  "; leave --max-levels out (embed chooses a level with room) or use a shorter payload");
          } catch (...) {
            robust_error = std::current_exception();
          }
        });
    if (fragile_error) std::rethrow_exception(fragile_error);
    if (robust_error) std::rethrow_exception(robust_error);
  }
  // One level's mark (if any) and synthesis, from level j to level j - 1.
  const auto mark_level = [&](int j) {
    progress.update(static_cast<double>(J - j) / J);
    LevelMarker* marker = nullptr;
    if (j == J && req.robust) {
      RobustPlan plan = std::move(*robust_plan);
      rep.robust_bits = plan.bits;
      rep.robust_edges = plan.used;
      rep.robust_repetitions = plan.repetitions;
      rep.robust_delta = plan.delta;
      robust = make_robust_marker(std::move(plan), *req.robust, params.robust.alpha);
      marker = robust.get();
    }
    if (j == hc_level) {
      HighCapacityPlan plan = plan_high_capacity(h, keys, params.hc);
      rep.hc_level = plan.level;
      rep.hc_group = plan.group;
      rep.hc_capacity_bits = plan.capacity_bits;
      rep.hc_used_bits = static_cast<long long>(req.high_capacity->size()) * 8 + kFrameOverheadBits;
      rep.hc_groups_used = static_cast<int>((rep.hc_used_bits + plan.bits_per_group - 1) / plan.bits_per_group);
      hc = make_high_capacity_marker(std::move(plan), *req.high_capacity, keys, params.hc.alpha);
      marker = hc.get();
    }
    if (j == 1 && req.fragile) {
      // Level 1's points are final now: the steps derive from them as a verifier will.
      fragile = make_fragile_marker(h, keys, params.fragile, digits, rep.fragile_steps, &level1_stars);
      marker = fragile.get();
      rep.fragile_edges = static_cast<int>(h.details[1].edges.size());
    }
    if (marker) marker->embed(h);
    if (marker && marker == fragile.get()) {
      rep.fragile_unguaranteed = fragile_unguaranteed_edges(*marker);
      rep.fragile_unmarked = fragile_unmarked_edges(*marker);
    }
    h.synthesize_step(j);
    // The points of level j - 1 are now final: check (and with a precision, choose on the grid) each odd
    // point so that its mark reads back exactly from what will be written.
    // Each odd point is checked against level j's points and its own WCV only (keeps() reads no other fine
    // point), so the points are worked out in blocks at once; the count is a sum of integers.
    // Stored exactly, the points of a marker that reads back exactly need no check, and the others no rounding.
    if (digits == 0 && (!marker || marker->reads_back_exactly())) return;
    const DetailLevel& d = h.details[j];
    std::vector<Vec3>& fine = h.levels[j - 1].points;
    const Hierarchy& ch = h;
    rep.unrepresentable += tbb::parallel_reduce(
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
  };
  // Levels J to 2 beside the caller's work, if any, then level 1.
  std::exception_ptr meanwhile_error;
  const auto coarser = [&] {
    for (int j = J; j >= 2; --j) mark_level(j);
  };
  if (meanwhile) {
    tbb::parallel_invoke(coarser, [&] {
      try {
        meanwhile();
      } catch (...) {
        meanwhile_error = std::current_exception();
      }
    });
  } else {
    coarser();
  }
  if (meanwhile_error) std::rethrow_exception(meanwhile_error);
  mark_level(1);
  progress.update(1.0);
  // Without an extraordinary vertex (all valences regular, as on a torus knot) each level's decomposition is
  // chosen from the WCV energies, which the marks change. Check that the marked mesh decomposes as the
  // original did; otherwise an extractor would read another structure and silently get wrong bits.
  bool pinned = true;
  for (int j = 1; j <= J; ++j) pinned = pinned && !std::isfinite(h.choice_gap[j]);
  if (!pinned) {
    Mesh marked;
    marked.points = h.levels[0].points;
    marked.faces = h.levels[0].faces;
    AnalysisOptions ao;
    ao.max_levels = J;
    const Hierarchy again = analyze(marked, ao);
    auto sorted_points = [](std::vector<Vec3> p) {
      std::sort(p.begin(), p.end(), [](const Vec3& a, const Vec3& b) {
        return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
      });
      return p;
    };
    for (int j = 1; j <= J; ++j)
      if (again.num_levels() < j || sorted_points(again.levels[j].points) != sorted_points(h.levels[j].points))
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
  std::exception_ptr marked_error;
  const std::function<void()> beside = marked ? marked(h, rep) : std::function<void()>{};
  tbb::parallel_invoke(
      [&] {
        if (!beside) return;
        try {
          beside();
        } catch (...) {
          marked_error = std::current_exception();
        }
      },
      [&] {
        for (int j = 1; j <= J; ++j) {
          DetailLevel& d = h.details[j];
          for (size_t e = 0; e < d.edges.size(); ++e) {
            d.wcv[e] = h.levels[j - 1].points[d.odd[e]] - predicted(h, j, static_cast<int>(e));
            d.residual[e] = Vec3{};
          }
        }
      },
      [&] {
        if (!robust) return;
        rep.robust_field = displacement_field(h, robust->level(), robust->deltas());
        rep.robust_displacement = summarize(rep.robust_field);
      },
      [&] {
        if (!hc) return;
        rep.hc_field = displacement_field(h, hc->level(), hc->deltas());
        rep.hc_displacement = summarize(rep.hc_field);
      },
      [&] {
        if (fragile) {
          rep.fragile_field = displacement_field(h, 1, fragile->deltas());
          rep.fragile_displacement = summarize(rep.fragile_field);
        }
        rep.total_field.resize(original.size());
        for (size_t i = 0; i < original.size(); ++i) rep.total_field[i] = norm(h.levels[0].points[i] - original[i]);
        rep.total_displacement = summarize(rep.total_field);
      });
  if (marked_error) std::rethrow_exception(marked_error);
  return rep;
}

namespace {
// The robust and (with `high_capacity`) high-capacity readings of `h` into `x` (each mark's error as its
// message; a cancel throws).
void read_payload_marks(const Hierarchy& h, const Keys& keys, const WatermarkParams& params, int robust_bits,
                        const std::optional<Bits>& expected, const Progress& progress, Extraction& x,
                        bool high_capacity = true) {
  try {
    if (robust_bits > 0) {
      x.robust = extract_robust(h, robust_bits, keys, params.robust, expected, progress);
    } else {
      // Framed: every frame length that fits, each geometry read once for all of them.
      RobustOptions ro = params.robust;
      ro.framed = true;
      const std::vector<int> lengths = robust_frame_lengths(h, ro, expected);
      if (lengths.empty())
        throw ParameterError(
            "level " + std::to_string(h.num_levels()) + " has " +
            std::to_string(h.details[h.num_levels()].edges.size()) + " edges" +
            (h.choice_gap[h.num_levels()] < Hierarchy::kAmbiguousGap ? " and an ambiguous decomposition" : "") +
            ": no robust frame fits (" +
            (expected ? std::to_string(robust_frame_bits(static_cast<int>(expected->size()))) : std::string("24")) +
            " bits at the least)");
      x.robust = finish_framed_reading(extract_robust_lengths(h, lengths, keys, ro, progress), lengths, expected);
    }
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    x.robust_error = e.what();
  }
  if (!high_capacity) return;
  try {
    x.high_capacity = extract_high_capacity(h, keys, params.hc);
  } catch (const Error& e) {
    x.hc_error = e.what();
  }
}

// extract_at_any_level's search below `first`, the reading at the deepest J: J - 1, J - 2, ... until a payload
// mark reads intact; the robust hypotheses of every J are summed. `first.fragile` is kept (level 1 is the
// same at every J). Where no J reads, the deepest J with a robust reading is returned.
void search_lower_levels(const Hierarchy& h, const Keys& keys, const WatermarkParams& params, int robust_bits,
                         const std::optional<Bits>& expected, const Progress& progress, bool high_capacity,
                         Extraction& first) {
  if (params.max_levels >= 0 || h.num_levels() <= 1) return;
  const auto reads = [](const Extraction& x) {
    return (x.robust && x.robust->checked && x.robust->intact) || (x.high_capacity && x.high_capacity->payload.intact);
  };
  int hypotheses = first.robust ? first.robust->hypotheses : 0, tried = 1;
  if (!reads(first)) {
    Hierarchy coarser = h;
    bool found = false;
    std::optional<Extraction> deepest_read;
    for (int j = h.num_levels() - 1; j >= 1; --j) {
      coarser.truncate(j);
      Extraction x;
      x.levels = j;
      read_payload_marks(coarser, keys, params, robust_bits, expected, progress, x, high_capacity);
      ++tried;
      if (x.robust) hypotheses += x.robust->hypotheses;
      if (reads(x)) {
        x.fragile = std::move(first.fragile);
        first = std::move(x);
        found = true;
        break;
      }
      if (!first.robust && !deepest_read && x.robust) deepest_read = std::move(x);
    }
    if (!found && deepest_read) {
      deepest_read->fragile = std::move(first.fragile);
      first = std::move(*deepest_read);
    }
  }
  first.levels_tried = tried;
  if (first.robust) first.robust->hypotheses = hypotheses;
}

// An extraction of `h` before any reading: the parameters checked (robust_bits 0: framed), J set; throws
// NotSemiregularError where `h` has no level.
Extraction empty_extraction(const Hierarchy& h, const WatermarkParams& params, int robust_bits) {
  // R is the argument here (0: framed); the aggregate's own may hold 0 for the same meaning.
  WatermarkParams checked = params;
  checked.robust_bits = robust_bits > 0 ? robust_bits : WatermarkParams{}.robust_bits;
  validate_parameters(checked);
  Extraction x;
  x.levels = h.num_levels();
  if (x.levels < 1) throw NotSemiregularError("the mesh lost its semiregular structure (" + h.stop_reason + ")");
  return x;
}
}  // namespace

Extraction extract_watermarks(const Hierarchy& h, const Keys& keys, const WatermarkParams& params, int robust_bits,
                              const std::optional<Bits>& expected, const Progress& progress) {
  Extraction x = empty_extraction(h, params, robust_bits);
  // The three readings are independent: they run at once (each is deterministic on its own).
  std::exception_ptr fragile_error;
  tbb::parallel_invoke(
      [&] { read_payload_marks(h, keys, params, robust_bits, expected, progress, x); },
      [&] {
        try {
          x.fragile = verify_fragile(h, keys, params.fragile, params.precision, progress);
        } catch (...) {
          fragile_error = std::current_exception();
        }
      });
  if (fragile_error) std::rethrow_exception(fragile_error);
  return x;
}

Extraction extract_at_any_level(const Hierarchy& h, const Keys& keys, const WatermarkParams& params, int robust_bits,
                                const std::optional<Bits>& expected, const Progress& progress) {
  Extraction first = extract_watermarks(h, keys, params, robust_bits, expected, progress);
  search_lower_levels(h, keys, params, robust_bits, expected, progress, true, first);
  return first;
}

Extraction extract_robust_at_any_level(const Hierarchy& h, const Keys& keys, const WatermarkParams& params,
                                       int robust_bits, const std::optional<Bits>& expected, const Progress& progress) {
  Extraction first = empty_extraction(h, params, robust_bits);
  read_payload_marks(h, keys, params, robust_bits, expected, progress, first, false);
  search_lower_levels(h, keys, params, robust_bits, expected, progress, false, first);
  return first;
}

FragileVerification authenticate_fragile(const Mesh& mesh, const std::string& name, const Keys& keys,
                                         const WatermarkParams& params, std::vector<int> opposites) {
  validate_soup(mesh, name);  // NaN, infinite or huge coordinates are a named error, not a reading
  AnalysisOptions ao;
  ao.max_levels = 1;  // the fragile mark lives at level 1: nothing coarser needs to be intact
  const Hierarchy h = analyze(mesh, ao, null_progress(), std::move(opposites));
  if (h.num_levels() >= 1) return verify_fragile(h, keys, params.fragile, params.precision);
  const PartialAnalysis pa = analyze_partial(mesh);
  if (pa.hierarchy.num_levels() < 1)
    throw NotSemiregularError(name + ": the mesh lost its semiregular structure everywhere (" + h.stop_reason +
                              "; no intact 1-to-4 group), it cannot be authenticated");
  FragileVerification v = verify_fragile(pa.hierarchy, keys, params.fragile, params.precision);
  v.partial = true;
  v.vertex_lost.assign(mesh.points.size(), 0);
  v.valid_vertices = v.invalid_vertices = 0;
  v.invalid_vertex_ids.clear();
  for (size_t i = 0; i < mesh.points.size(); ++i) {
    if (!pa.covered[i]) {
      v.vertex_lost[i] = 1;
      v.vertex_valid[i] = 0;
      ++v.structure_lost_vertices;
    } else if (v.vertex_valid[i]) {
      ++v.valid_vertices;
    } else {
      ++v.invalid_vertices;
      v.invalid_vertex_ids.push_back(static_cast<int>(i));
    }
  }
  return v;
}

void set_robust_payload(EmbedRequest& request, const Bits& payload, RobustKind kind, const RobustOptions& o) {
  request.robust_framed = !is_paper_mode(o);
  request.robust = request.robust_framed ? frame_robust(payload, kind) : payload;
}

std::string robust_fragile_clash() {
  return "the robust mark (at the coarsest level) and the fragile mark (at level 1) would share level 1 at J = 1, "
         "and the fragile mark would overwrite the robust one; leave --max-levels out or give 2 or more";
}

std::string embed_problem_at(const Hierarchy& h, const EmbedRequest& request, const WatermarkParams& params, int J) {
  if (J < 1 || J > h.num_levels()) return "the mesh has no level " + std::to_string(J);
  const std::string at = " at J = " + std::to_string(J);
  if (request.robust && request.fragile && J == 1) return robust_fragile_clash();
  if (request.robust &&
      !robust_fits(h, J, static_cast<int>(request.robust->size()), params.robust, request.robust_framed))
    return (request.robust_framed ? "the robust frame of " + std::to_string(request.robust->size()) +
                                        " bits (the payload with its header, coded with its check)"
                                  : "the robust payload of " + std::to_string(request.robust->size()) + " bits") +
           " does not fit" + at +
           (h.choice_gap[J] < Hierarchy::kAmbiguousGap ? " (its decomposition is ambiguous)"
                                                       : " (" + std::to_string(h.details[J].edges.size()) + " edges)");
  if (request.high_capacity) {
    WatermarkParams read = params;
    read.max_levels = J;
    const Capacities c = capacities(h, read);
    if (!c.hc_problem.empty()) return "high-capacity" + at + ": " + c.hc_problem;
    const long long need = static_cast<long long>(frame_payload(*request.high_capacity, Key32{}).size());
    if (c.hc_bits < need)
      return "the high-capacity payload needs " + std::to_string(need) + " bits with its frame; level " +
             std::to_string(c.hc_level) + " holds " + std::to_string(c.hc_bits);
  }
  return "";
}

int automatic_levels(const Hierarchy& h, const EmbedRequest& request, const WatermarkParams& params) {
  for (int j = h.num_levels(); j >= 1; --j)
    if (embed_problem_at(h, request, params, j).empty()) return j;
  return h.num_levels();
}

std::string no_level_fits(const Hierarchy& h, const EmbedRequest& request, const WatermarkParams& params) {
  // Each level's first obstacle, in three kinds, each said once over the levels it stops.
  std::vector<int> robust_j, hc_j;
  std::string hc_best;  // the high-capacity obstacle where its level holds the most
  long long hc_most = -2;
  bool clash = false;
  for (int j = h.num_levels(); j >= 1; --j) {
    if (embed_problem_at(h, request, params, j).empty()) return "";
    if (request.robust && request.fragile && j == 1) {
      clash = true;
    } else if (request.robust &&
               !robust_fits(h, j, static_cast<int>(request.robust->size()), params.robust, request.robust_framed)) {
      robust_j.push_back(j);
    } else {
      hc_j.push_back(j);
      WatermarkParams read = params;
      read.max_levels = j;
      const long long holds = capacities(h, read).hc_bits;
      if (holds > hc_most) {
        hc_most = holds;
        hc_best = embed_problem_at(h, request, params, j);
      }
    }
  }
  const auto levels = [&](const std::vector<int>& js) {
    std::string t = "J = " + std::to_string(js.front());
    if (js.size() > 1) t += " to " + std::to_string(js.back());
    return t;
  };
  std::vector<std::string> parts;
  if (!robust_j.empty()) {
    const size_t n = request.robust->size();
    parts.push_back((request.robust_framed ? "the robust frame of " + std::to_string(n) +
                                                 " bits (the payload with its header, coded with its check)"
                                           : "the robust payload of " + std::to_string(n) + " bits") +
                    " needs more usable edges than " + levels(robust_j) + " have (" +
                    std::to_string(h.details[robust_j.front()].edges.size()) +
                    (robust_j.size() > 1 ? " to " + std::to_string(h.details[robust_j.back()].edges.size()) : "") +
                    ")");
  }
  if (!hc_j.empty())
    parts.push_back(levels(hc_j) + (hc_j.size() > 1 ? " leave" : " leaves") +
                    " no room for the high-capacity payload (" + hc_best + ")");
  if (clash) parts.push_back("at J = 1 the robust and the fragile mark would share level 1");
  std::string why;
  for (size_t i = 0; i < parts.size(); ++i) why += (i ? (i + 1 == parts.size() ? ", and " : ", ") : "") + parts[i];
  const bool both = request.robust && request.high_capacity;
  return "no level of this mesh has room for " + std::string(both ? "the payloads together" : "the payload") + ": " +
         why + (both ? "; a shorter robust or high-capacity text, or one of them alone, may fit" : "; use a shorter payload");
}

Capacities capacities(const Hierarchy& h, const WatermarkParams& params) {
  Capacities c;
  // A hierarchy analysed deeper than params.max_levels is read as if the analysis had stopped there.
  const int J = params.max_levels > 0 ? std::min(params.max_levels, h.num_levels()) : h.num_levels();
  if (J < 1) return c;
  c.robust_edges = static_cast<int>(h.details[J].edges.size());
  if (params.robust.max_edges > 0) c.robust_edges = std::min(c.robust_edges, params.robust.max_edges);
  c.fragile_edges = static_cast<int>(h.details[1].edges.size());
  try {
    check_high_capacity_options(params.hc);  // before G divides anything
    c.hc_level = resolve_hc_level(h, params.hc, J);
    const int groups = static_cast<int>(h.details[c.hc_level].edges.size()) / params.hc.group;
    c.hc_bits = static_cast<long long>(groups) * permutation_bits(params.hc.group);
  } catch (const Error& e) {
    c.hc_problem = e.what();
  }
  return c;
}

}  // namespace hwm
