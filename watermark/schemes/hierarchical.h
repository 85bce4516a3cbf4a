// The hierarchical framework (Section II, Fig. 2): robust mark after the full analysis, high-capacity mark
// during synthesis at level H, fragile mark at level 1, each alone or together; a later mark never changes
// what an earlier one extracts because it only moves finer levels. With a storage precision the points
// of each level are chosen on the file's grid as soon as they are final (precision_grid.h).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "keys/keys.h"
#include "schemes/fragile.h"
#include "schemes/high_capacity.h"
#include "schemes/robust.h"

namespace hwm {

// Every tunable value of the three marks (the parameter table, schemes/parameters.h, lists each with its range):
// one aggregate that the library, the command line, params files, --batch, the viewer and Python all use.
struct WatermarkParams {
  RobustOptions robust;
  HighCapacityOptions hc;
  FragileOptions fragile;
  int max_levels = -1;   // analysis depth (J); the robust mark lives at level J
  int precision = 0;     // significant digits of the output file (0: exact doubles)
  int robust_bits = 64;  // R: the payload bits an unframed (--paper, --robust-bits) extraction reads
};

// The analysis depth the parameters ask for (max_levels), for analyze().
inline AnalysisOptions analysis_options(const WatermarkParams& p) {
  AnalysisOptions ao;
  ao.max_levels = p.max_levels;
  return ao;
}

struct EmbedRequest {
  std::optional<Bits> robust;
  // `robust` is a robust frame (frame_robust, payload.h): it needs a code with its check to be found.
  bool robust_framed = false;
  std::optional<std::vector<std::uint8_t>> high_capacity;
  bool fragile = false;
};

struct Displacement {
  double max = 0, mean = 0;
};

struct EmbedReport {
  int levels = 0;
  // Robust
  int robust_bits = 0, robust_edges = 0, robust_repetitions = 0;
  double robust_delta = 0;
  Displacement robust_displacement;
  // High capacity
  int hc_level = 0, hc_group = 0, hc_groups_used = 0;
  long long hc_capacity_bits = 0, hc_used_bits = 0;
  HighCapacityEmbedding hc;  // the whole report of the high-capacity mark (the fields above are its summary)
  Displacement hc_displacement;
  // Fragile
  int fragile_edges = 0;
  FragileSteps fragile_steps;
  int fragile_unguaranteed = 0;  // edges whose codeword could not keep the whole tolerance
  int fragile_unmarked = 0;      // of those, edges with a degenerate frame, which carry no mark (read invalid)
  Displacement fragile_displacement;
  Displacement total_displacement;
  // Odd points for which no representable point kept the mark (0 in every test).
  int unrepresentable = 0;
  // Per-vertex displacement of each mark and of all (input order), for heatmaps.
  std::vector<double> robust_field, hc_field, fragile_field, total_field;
};

// What an embedding could not fully deliver, one sentence each ("12 level-1 edges have no frame at this
// precision"): `hwm embed` prints them as warnings, the viewer shows them with the embedding's figures.
std::vector<std::string> embed_warnings(const EmbedReport& r);
// What it delivered short of its guarantee, where no test has seen it matter ("182 of 12288 fragile edges
// (1.5%) keep the storage tolerance short of the worst case"): printed as notes, shown beside the warnings.
std::vector<std::string> embed_notes(const EmbedReport& r);

// Embeds into `h` (analysed from the original mesh) in place; h.levels[0].points is the result.
// Throws ParameterError when nothing is asked or a payload does not fit.
// `marked`, when given, is called once the marked points are final and checked (the report has everything but
// the displacements and fields then); what it returns, if anything, runs beside the displacement fields and
// the final WCVs, and may read the connectivity and h.levels[0]'s points only. hwm embed writes its output in
// the call and syncs it beside the fields. What the returned work throws is rethrown once the
// rest is done.
// `meanwhile`, when given, runs beside the marks of levels J to 2 (the robust mark's Jacobi steps and the
// syntheses, which leave a core idle) and may read h.levels[0].faces only; hwm embed formats the start of its
// output's face section there. What it throws is rethrown after those marks, before level 1 is
// marked.
using MarkedCallback = std::function<std::function<void()>(const Hierarchy& h, const EmbedReport& so_far)>;
EmbedReport embed_watermarks(Hierarchy& h, const EmbedRequest& request, const Keys& keys, const WatermarkParams& params,
                             Progress& progress = null_progress(), const MarkedCallback& marked = {},
                             const std::function<void()>& meanwhile = {});

// Blind extraction of all three marks from an analysed mesh; a mark that cannot be read (wrong level,
// ambiguous decomposition) gives its error message instead of throwing, so one report covers all three.
struct Extraction {
  int levels = 0;
  int levels_tried = 1;  // extract_at_any_level: how many J were read (the robust hypotheses count them all)
  std::optional<RobustExtraction> robust;
  std::string robust_error;
  std::optional<HighCapacityExtraction> high_capacity;
  std::string hc_error;
  FragileVerification fragile;
};
// `robust_bits` > 0 reads that many payload bits as they were embedded (the paper's scheme, --robust-bits);
// 0 reads the robust frame (payload.h): every frame length that fits, or that of `expected`, and returns the
// payload its header describes (RobustExtraction::frame_bits, text).
// `progress` is checked in the robust mark's smoothing hypotheses and the fragile mark's scale search; a stop
// throws Cancelled (never reported as a mark's error).
Extraction extract_watermarks(const Hierarchy& h, const Keys& keys, const WatermarkParams& params, int robust_bits,
                              const std::optional<Bits>& expected = std::nullopt,
                              const Progress& progress = null_progress());

// With max levels automatic (params.max_levels < 0), the J a mark was embedded at is not known: `h` (analysed
// as deep as it goes) is read at J, then J - 1, ... 1 until the robust or the high-capacity mark reads
// intact (the first such J; `levels` says which, `levels_tried` how many). The robust mark's hypotheses are
// summed over every J tried, so its false-positive bound counts them all. When no J reads a mark, the reading
// at the deepest J is returned. With max levels given, one extract_watermarks.
Extraction extract_at_any_level(const Hierarchy& h, const Keys& keys, const WatermarkParams& params, int robust_bits,
                                const std::optional<Bits>& expected = std::nullopt,
                                const Progress& progress = null_progress());

// The same search for the robust mark alone (no high-capacity reading, no fragile verification): what the
// informed route asks of the reference and of the resampled surface.
Extraction extract_robust_at_any_level(const Hierarchy& h, const Keys& keys, const WatermarkParams& params,
                                       int robust_bits, const std::optional<Bits>& expected = std::nullopt,
                                       const Progress& progress = null_progress());

// Authentication of any manifold triangle mesh: the fragile verification on the full analysis
// when the mesh is semiregular to level 1, else on the partial analysis (wavelet/partial_analysis.h), whose
// uncovered vertices are "structure lost". Throws NotSemiregularError naming `name` when no 1-to-4 group is
// intact: such a mesh is never reported as authentic; MeshError for NaN, infinite or huge coordinates.
// `opposites`: validation's opposite half-edge table for mesh.faces, if the caller has it (see analyze()).
FragileVerification authenticate_fragile(const Mesh& mesh, const std::string& name, const Keys& keys,
                                         const WatermarkParams& params, std::vector<int> opposites = {});

// Capacities at the current parameters (for reports and the viewer's info panel); -1 where not applicable.
struct Capacities {
  int robust_edges = -1;
  long long hc_bits = -1;
  int hc_level = -1;
  int fragile_edges = -1;
  std::string hc_problem;
};
Capacities capacities(const Hierarchy& h, const WatermarkParams& params);

// Puts `payload` into `request` as every front end embeds it: in the robust frame (payload.h) of `kind`,
// `robust_framed` set, except under the paper's scheme (is_paper_mode(o)), which embeds the bits as they are.
// Throws ParameterError for a payload the frame cannot hold.
void set_robust_payload(EmbedRequest& request, const Bits& payload, RobustKind kind, const RobustOptions& o);

// The coarsest level J with room for what `request` embeds (the robust payload's coded bits on an unambiguous
// level, the high-capacity payload with its frame at its level), which `hwm embed` and the viewer choose when
// max levels is automatic (-1); h.num_levels() when no level has room (the marks' own errors then say why).
int automatic_levels(const Hierarchy& h, const EmbedRequest& request, const WatermarkParams& params);
// Why no level has room for `request`, every level's reason in a sentence ("" when some level has room):
// what hwm embed and the viewer say instead of the deepest level's error when max levels is automatic.
std::string no_level_fits(const Hierarchy& h, const EmbedRequest& request, const WatermarkParams& params);
// The refusal of a robust and a fragile mark on the same level (J = 1).
std::string robust_fragile_clash();
// Why `request` cannot be embedded into `h` read at J levels, in a sentence ("" when it can): the robust
// payload's coded bits do not fit level J or its decomposition is ambiguous, or the high-capacity payload
// with its frame does not fit its level (or the level does not exist). The viewer keeps Embed off with it.
std::string embed_problem_at(const Hierarchy& h, const EmbedRequest& request, const WatermarkParams& params, int J);

}  // namespace hwm
