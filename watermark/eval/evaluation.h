// The evaluation harness of Section VII: embed once, run an attack grid (the paper's Tables IV-VI plus the
// levels of the 3D mesh watermarking benchmark, Wang et al. SMI 2010), extract after each attack, measure the
// distortion, and the ROC analysis of Section VII-C (random payloads and keys, right against wrong key,
// Gaussian fits, equal error rate). Grid items and ROC runs are spread over every core with oneTBB; each
// result lands in its own slot, so the numbers do not depend on the thread count.
#pragma once

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "attacks/attacks.h"
#include "core/progress.h"
#include "schemes/hierarchical.h"

namespace hwm {

struct GridLevel {
  std::string family;  // "noise", "smoothing", "quantization", "quantization (bbox)", ...
  std::string label;   // "0.25%", "30 iterations", "8 bits"
  AttackOptions attack;
  int seeds = 1;       // the attack is run with seeds 1..seeds and averaged (five for noise, as the paper)
  double paper_correlation = NAN;  // the paper's Rabbit (Tables IV-VI), where the level is in the paper
  // What the paper says of its high-capacity mark at this level (Section VII-B: it "can resist until about
  // 0.002% to 0.004% random additive noise"): "yes", "no", or empty where it says nothing.
  std::string paper_hc;
};
// The paper's grid (noise 0.05 / 0.25 / 0.5 %, smoothing 10 / 30 / 50 at lambda 0.1, centre quantisation
// 9 / 8 / 7 bits) and, with `benchmark`, the SMI 2010 benchmark's levels (noise 0.1 / 0.3 %, smoothing 5,
// bbox quantisation 11 / 10 / 9 / 8 / 7 bits), plus vertex reordering and a similarity transform, and the
// high-capacity family (docs/high_capacity.md): noise 0.002 / 0.004 / 0.005 / 0.02 / 0.05 %, bbox quantisation
// 16 / 14 / 12 / 11 bits, a similarity with reordering stored at 7 digits.
std::vector<GridLevel> default_grid(bool benchmark = true);

// Connectivity attacks read by the informed extraction with the watermarked mesh as the reference
// (docs/informed.md): simplify 0.5 / 0.25 / 0.1, subdivide midpoint / loop, crop 0.1 / 0.3 / 0.5, and chains
// with a similarity, reordering and noise.
std::vector<GridLevel> connectivity_grid();

struct EvalOptions {
  WatermarkParams params;
  std::string key = "hwm eval key";
  Bits robust = bits_from_hex("c0ffee0123456789");
  std::string hc_text = "hwm evaluation payload";
  std::vector<GridLevel> grid = default_grid();
  std::vector<GridLevel> connectivity = connectivity_grid();  // empty: no informed rows
  // A second robust configuration run on the same grid side by side (its own embedding, same payload, key
  // and other parameters): by default the paper's length sync with a majority vote, and then the paper's
  // high-capacity scheme too.
  std::optional<RobustOptions> compare;
  bool roc = true;
  int roc_runs = 100;
  std::vector<GridLevel> roc_attacks;  // empty: noise 0.05 / 0.15 / 0.25 / 0.5 % and smoothing 10 / 30 / 50
  int threads = 0;                     // 0: every core
  long long samples = 0;               // Metro samples per direction (0: Metro's default 10 x F)
  std::function<void(int done, int total, const std::string& what)> on_step;  // called from worker threads, serialised
};

struct EvalRow {
  std::string family, label, description;
  int runs = 0;
  double mrms = 0, hd = 0;          // 1e-3 of the unit-sphere mesh (the input is normalised first)
  double msdm = -1;                 // -1 when the attack changed the connectivity
  double correlation = 0, ber = 0;  // robust mark, averaged over the seeds
  double compare_correlation = NAN, compare_ber = NAN;  // the compared configuration
  double paper_correlation = NAN;
  double hc_intact = 0;             // fraction of runs whose high-capacity payload came back intact
  double compare_hc_intact = NAN;   // the same for the compared configuration (the paper's permutation code)
  std::string paper_hc;             // GridLevel::paper_hc
  double fragile_invalid = 0;       // fraction of vertices the fragile mark flags
  bool structure_lost = false;
};

// One connectivity attack: the informed reading beside the blind one (which the structure loss defeats).
struct ConnectivityRow {
  std::string label, description;
  int vertices = 0;                  // of the attacked mesh
  double informed_correlation = 0;   // with the watermarked mesh as the reference
  bool informed_intact = false;
  int erased_edges = 0, marked_edges = 0;
  double rms_residual = 0;           // of the registration, fraction of the diagonal
  double ms = 0;                     // the informed extraction, registration included
  double blind_correlation = 0;      // the blind route of this configuration (0 when the structure is lost)
  double compare_blind_correlation = NAN;  // the compared (paper) configuration, blind
  bool structure_lost = false;
};

struct RocCurve {
  std::string attack;
  double mean_right = 0, sd_right = 0, mean_wrong = 0, sd_wrong = 0;
  double eer = 0, eer_threshold = 0;
  std::vector<double> right, wrong;  // correlations, per run
  std::vector<std::array<double, 3>> points;  // threshold, P_fp, P_fn
};

struct EvalResult {
  int vertices = 0, levels = 0;
  double embed_ms = 0, extract_ms = 0;
  double mrms = 0, hd = 0;  // of the watermark, 1e-3 of the unit sphere
  double msdm = 0;
  double correlation = 0;   // without attack
  double compare_mrms = NAN, compare_correlation = NAN, compare_msdm = NAN;
  bool hc_intact = false, compare_hc_intact = false;
  int fragile_invalid = 0;
  EmbedReport report;
  std::vector<EvalRow> rows;
  std::vector<ConnectivityRow> connectivity;
  std::vector<RocCurve> roc;
};

// Throws like embed_watermarks; `mesh` need not be normalised.
EvalResult evaluate(const Mesh& mesh, const EvalOptions& o, Progress& progress = null_progress());

}  // namespace hwm
