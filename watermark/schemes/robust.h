// Blind robust watermark (Section IV, Algorithm 1, eqs. (1) and (2)): the norms of the coarsest level's
// WCVs, taken in descending order of their edges' lengths, carry R bits by 2-symbol scalar Costa
// quantisation with step Delta_rob = l_av / epsilon_rob, keyed dither U(-Delta/4, Delta/4) from K_rob and
// compensation alpha_rob; the payload repeats over successive groups of R edges (the paper's first
// repetition scheme) and extraction takes a majority vote.
#pragma once

#include <memory>
#include <optional>

#include "keys/keys.h"
#include "schemes/marker.h"
#include "schemes/payload.h"
#include "schemes/scalar_costa.h"

namespace hwm {

struct RobustOptions {
  double epsilon = 19;  // epsilon_rob: Delta_rob = l_av / epsilon_rob (Algorithm 1 step 3)
  double alpha = 0.5;   // alpha_rob, eq. (2); 0.5 gives perfect security
  int max_edges = 0;    // use at most this many of the longest edges (0: all; the paper used 64 on Feline)
};

struct RobustPlan {
  int level = 0;
  int bits = 0;         // R
  int edges = 0;        // N_J
  int used = 0;         // edges carrying the mark: repetitions * R
  int repetitions = 0;
  double l_av = 0, delta = 0;
  std::vector<int> order;          // edges by descending length
  std::vector<ScalarCosta> quantizer;  // per rank
  std::vector<std::uint8_t> scramble;  // per rank: keyed bit XORed with the payload bit
};

// Throws ParameterError when R bits do not fit (N_J < R) or the parameters are out of range.
RobustPlan plan_robust(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o);

// The marker for a plan made by plan_robust with payload.size() bits.
std::unique_ptr<LevelMarker> make_robust_marker(RobustPlan plan, const Bits& payload, double alpha);

struct RobustExtraction {
  Bits bits;
  std::vector<double> margins;     // per bit: (agreeing - disagreeing votes) / repetitions, in [0, 1]
  std::vector<double> soft;        // per bit: mean signed distance to the boundary / (Delta / 4), + for 1
  int repetitions = 0, edges_used = 0;
  double delta = 0;
  std::optional<double> correlation, ber;  // with an expected payload
};

RobustExtraction extract_robust(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o,
                                const std::optional<Bits>& expected = std::nullopt);

}  // namespace hwm
