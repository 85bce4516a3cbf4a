// Blind high-capacity watermark at level H, two schemes. The default is hwm's coded mark (hc_coded.h:
// topology-synchronised dither modulation under a Reed-Solomon code, docs/high_capacity.md); --paper or
// --hc-scheme paper gives Section V's permutation code (Algorithm 2, eq. (3)): at level H the edges, by descending
// length, form groups of G; in each group the ascending order of the WCV-norm residues modulo
// p = l_av / epsilon_hc is a permutation that carries floor(log2 G!) bits (lexicographic ranking, exact
// with GMP). New norms by eq. (3), then the compensation alpha_hc and a keyed dither from K_hc (step 9):
// residues are taken of |c| - t_i with t_i ~ U(0, p), so that without K_hc the permutation is unknown.
// The payload is framed (length, bytes, keyed checksum) so extraction says whether it came back intact.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "keys/keys.h"
#include "schemes/hc_coded.h"
#include "schemes/marker.h"
#include "schemes/payload.h"

namespace hwm {

struct HighCapacityOptions {
  enum class Scheme { kCoded, kPaper };
  Scheme scheme = Scheme::kCoded;
  int level = -1;        // H, 1 < H < J; -1: 2 (coded), J - 1 (paper)
  // The paper's scheme:
  int group = 40;        // G
  double epsilon = 100;  // epsilon_hc: p = l_av / epsilon_hc
  double alpha = 1.0;    // compensation of the residue (1: exact eq. (3)); below 1 the slots shrink
  // The coded scheme:
  double step = 0.0025;  // the largest modulation step over the mean centroid distance of level H's points
  // B: the payload must survive B-bit bbox quantisation by the model, with the smallest step that does it;
  // 0 (automatic): the same for kHcDefaultTarget bits where the payload can have it, else the largest step.
  int robustness = 0;
};
const char* hc_scheme_name(HighCapacityOptions::Scheme s);  // "coded", "paper"
inline constexpr int kHcDefaultTarget = 12;

struct HighCapacityPlan {
  int level = 0, group = 0, edges = 0, groups = 0, bits_per_group = 0;
  long long capacity_bits = 0;
  double l_av = 0, p = 0;
  std::vector<int> order;
  std::vector<double> dither;  // per rank, in [0, p)
};

// `levels` >= 0 reads the hierarchy as if the analysis stopped there (the viewer's capacities). Throws ParameterError.
int resolve_hc_level(const Hierarchy& h, const HighCapacityOptions& o, int levels = -1);
HighCapacityPlan plan_high_capacity(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o);
// Throws ParameterError unless 2 <= G <= 100000, epsilon_hc > 0 and alpha_hc in (0, 1].
void check_high_capacity_options(const HighCapacityOptions& o);
// floor(log2 G!) exactly.
int permutation_bits(int group);

// The marker for a plan made by plan_high_capacity; throws ParameterError when the framed payload does not fit.
std::unique_ptr<LevelMarker> make_high_capacity_marker(HighCapacityPlan plan, const std::vector<std::uint8_t>& payload,
                                                       const Keys& keys, double alpha);

struct HighCapacityExtraction {
  HighCapacityOptions::Scheme scheme = HighCapacityOptions::Scheme::kCoded;
  Unframed payload;
  int level = 0, groups_read = 0, invalid_groups = 0;  // the paper's scheme
  long long capacity_bits = 0;
  // The coded scheme: synchronisation hypotheses decoded, the one that verified, the symbol size and the
  // fewest copies of a symbol, bytes the Reed-Solomon decoder corrected and erased.
  int hypotheses = 0, seed_candidate = -1, symbol_bits = 0, copies = 0, corrected_bytes = 0, erased_bytes = 0;
  int step_index = 0;
  double false_positive_bound = 0;  // hypotheses x 2^-64 (coded), 2^-32 (the paper's frame)
};

// What the embedder reports of the high-capacity mark (EmbedReport::hc).
struct HighCapacityEmbedding {
  HighCapacityOptions::Scheme scheme = HighCapacityOptions::Scheme::kCoded;
  int level = 0, group = 0, groups_used = 0;
  long long capacity_bits = 0, used_bits = 0;
  // The coded scheme:
  int symbol_bits = 0, copies = 0, codewords = 0, coefficients = 0;
  double step = 0, max_step = 0;  // the payload's step and the largest (the header's), absolute
  int target_bits = 0;            // the quantisation the step was chosen for
  bool target_met = false;        // false: the payload only has the largest step (robustness automatic)
  double compensation = 1;        // the fraction of the way to its lattice point each payload slot moved
  CodedSurvival survives;
};
// The marker of `payload` at the options' level (the caller resolved it), with its report. Throws
// ParameterError when the payload does not fit, or (coded, robustness B) does not survive B bits.
std::unique_ptr<LevelMarker> make_hc_marker(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o,
                                            const std::vector<std::uint8_t>& payload, HighCapacityEmbedding* report);
// The payload capacity in bits at the options (level resolved for `levels`, as resolve_hc_level).
long long hc_capacity_bits(const Hierarchy& h, const HighCapacityOptions& o, int level);
HighCapacityExtraction extract_high_capacity(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o);

// The capacity against robustness at each level H of `h` (hwm info): the paper's capacity in bits, the coded
// capacity in bytes, the bytes that survive each of kTradeoffBits by the noise model at the options' largest
// step, and what a 64-byte text embedded with the automatic robustness survives.
inline constexpr int kTradeoffBits[] = {16, 14, 12, 11, 10};
struct HcTradeoff {
  int level = 0, edges = 0;
  long long paper_bits = 0;
  int coded_bytes = 0;
  std::vector<int> bytes_at;  // per kTradeoffBits
  CodedSurvival text64;
};
std::vector<HcTradeoff> hc_tradeoff(const Hierarchy& h, const HighCapacityOptions& o);

// Lexicographic ranking of permutations of 1..n (exposed for tests): rank <-> sequence.
std::vector<int> unrank_permutation(const Bits& bits, int n);
Bits rank_permutation(const std::vector<int>& perm, int bits, bool* in_range = nullptr);

}  // namespace hwm
