// Blind high-capacity watermark (Section V, Algorithm 2, eq. (3)): at level H the edges, by descending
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
#include "schemes/marker.h"
#include "schemes/payload.h"

namespace hwm {

struct HighCapacityOptions {
  int level = -1;        // H, 1 < H < J; -1: J - 1
  int group = 40;        // G
  double epsilon = 100;  // epsilon_hc: p = l_av / epsilon_hc
  double alpha = 1.0;    // compensation of the residue (1: exact eq. (3)); below 1 the slots shrink
};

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
  Unframed payload;
  int level = 0, groups_read = 0, invalid_groups = 0;
  long long capacity_bits = 0;
};
HighCapacityExtraction extract_high_capacity(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o);

// Lexicographic ranking of permutations of 1..n (exposed for tests): rank <-> sequence.
std::vector<int> unrank_permutation(const Bits& bits, int n);
Bits rank_permutation(const std::vector<int>& perm, int bits, bool* in_range = nullptr);

}  // namespace hwm
