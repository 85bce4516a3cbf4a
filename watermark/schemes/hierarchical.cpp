#include "schemes/hierarchical.h"

#include "schemes/parameters.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>

#include "core/error.h"
#include "core/parallel.h"
#include "schemes/precision_grid.h"
#include "wavelet/partial_analysis.h"

namespace hwm {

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
  const auto robust_reads = [](const Extraction& x) { return x.robust && x.robust->checked && x.robust->intact; };
  const auto hc_reads = [](const Extraction& x) { return x.high_capacity && x.high_capacity->payload.intact; };
  int hypotheses = first.robust ? first.robust->hypotheses : 0, tried = 1;
  if (!robust_reads(first)) {
    // The coded high-capacity mark lives at level 2 whatever J is: it may read at a J where the robust mark
    // does not, so the search goes on for the robust mark and keeps the first intact high-capacity reading.
    std::optional<HighCapacityExtraction> hc_read;
    if (hc_reads(first)) hc_read = first.high_capacity;
    Hierarchy coarser = h;
    bool found = false;
    std::optional<Extraction> deepest_read, hc_first;
    for (int j = h.num_levels() - 1; j >= 1; --j) {
      coarser.truncate(j);
      Extraction x;
      x.levels = j;
      read_payload_marks(coarser, keys, params, robust_bits, expected, progress, x, high_capacity);
      ++tried;
      if (x.robust) hypotheses += x.robust->hypotheses;
      if (robust_reads(x)) {
        if (!hc_reads(x) && hc_read) x.high_capacity = hc_read, x.hc_error.clear();
        x.fragile = std::move(first.fragile);
        first = std::move(x);
        found = true;
        break;
      }
      if (!hc_read && hc_reads(x)) hc_read = x.high_capacity, hc_first = std::move(x);
      else if (!first.robust && !deepest_read && x.robust) deepest_read = std::move(x);
    }
    if (!found && !hc_reads(first) && (hc_first || deepest_read)) {
      Extraction& x = hc_first ? *hc_first : *deepest_read;
      x.fragile = std::move(first.fragile);
      first = std::move(x);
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
  run_beside([&] { read_payload_marks(h, keys, params, robust_bits, expected, progress, x); },
             [&] { x.fragile = verify_fragile(h, keys, params.fragile, params.precision, progress); });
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
    const long long need = params.hc.scheme == HighCapacityOptions::Scheme::kPaper
                               ? static_cast<long long>(frame_payload(*request.high_capacity, Key32{}).size())
                               : 8LL * static_cast<long long>(request.high_capacity->size());
    if (c.hc_bits < need)
      return "the high-capacity payload needs " + std::to_string(need) +
             (params.hc.scheme == HighCapacityOptions::Scheme::kPaper ? " bits with its frame" : " bits") +
             (params.hc.scheme == HighCapacityOptions::Scheme::kCoded && params.hc.robustness
                  ? " to survive " + std::to_string(params.hc.robustness) + "-bit quantisation (--hc-robustness)"
                  : std::string()) +
             "; level " +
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
    c.hc_bits = hc_capacity_bits(h, params.hc, c.hc_level);
  } catch (const Error& e) {
    c.hc_problem = e.what();
  }
  return c;
}

}  // namespace hwm
