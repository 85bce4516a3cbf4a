#include "schemes/robust.h"

#include <cmath>

#include "core/error.h"
#include "core/mesh_stats.h"
#include "schemes/edge_order.h"

namespace hwm {

RobustPlan plan_robust(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o) {
  if (h.num_levels() < 1) throw NotSemiregularError("the robust mark needs at least one subdivision level");
  if (!(o.epsilon > 0)) throw ParameterError("epsilon_rob must be positive");
  if (!(o.alpha > 0 && o.alpha <= 1)) throw ParameterError("alpha_rob must be in (0, 1]");
  if (bits < 1) throw ParameterError("the robust payload is empty");
  RobustPlan p;
  p.level = h.num_levels();
  if (h.choice_gap[p.level] < Hierarchy::kAmbiguousGap)
    throw ParameterError("the decomposition of level " + std::to_string(p.level) +
                         " is ambiguous (no extraordinary vertex; its candidate decompositions differ by " +
                         std::to_string(h.choice_gap[p.level] * 100) + "% in energy), so a robust mark there could not "
                         "be found again; use --max-levels " + std::to_string(p.level - 1));
  p.bits = bits;
  const DetailLevel& d = h.details[p.level];
  p.edges = static_cast<int>(d.edges.size());
  int usable = p.edges;
  if (o.max_edges > 0 && o.max_edges < usable) usable = o.max_edges;
  if (usable < bits)
    throw ParameterError("robust payload of " + std::to_string(bits) + " bits does not fit: the coarsest level (" +
                         std::to_string(p.level) + ") has " + std::to_string(usable) + " usable edges" +
                         " (try a smaller payload or --max-levels to stop the analysis at a finer level)");
  p.repetitions = usable / bits;
  p.used = p.repetitions * bits;
  p.l_av = mean_edge_length(h.levels[p.level].points, d.edges);
  p.delta = p.l_av / o.epsilon;
  p.order = edges_by_length(h, p.level);
  KeyedStream s(keys.get(KeyId::kRob));
  p.quantizer.resize(p.used);
  for (int i = 0; i < p.used; ++i)
    p.quantizer[i] = ScalarCosta{p.delta, 2, s.uniform(-p.delta / 4, p.delta / 4)};  // eq. (1)
  // A dither of +-Delta/4 alone lets a wrong key decode about 3/4 of the edges correctly, so each rank's
  // symbol is also XORed with a keyed bit (stream 1 of K_rob): with a wrong key the bits are random.
  KeyedStream scramble(keys.get(KeyId::kRob), 1);
  p.scramble.resize(p.used);
  for (int i = 0; i < p.used; ++i) p.scramble[i] = static_cast<std::uint8_t>(scramble.bit());
  return p;
}

namespace {

class RobustMarker : public LevelMarker {
 public:
  RobustMarker(RobustPlan plan, Bits payload, double alpha)
      : plan_(std::move(plan)), payload_(std::move(payload)), alpha_(alpha), rank_(plan_.edges, -1) {
    for (int i = 0; i < plan_.used; ++i) rank_[plan_.order[i]] = i;
  }
  int level() const override { return plan_.level; }
  bool marked(int e) const override { return rank_[e] >= 0; }
  void embed(Hierarchy& h) override {
    for (int i = 0; i < plan_.used; ++i) {
      const int e = plan_.order[i];
      const Vec3 c = h.details[level()].wcv[e];
      const double n = norm(c);
      const double u = plan_.quantizer[i].nearest_with_symbol(n, symbol(i));
      const double n_hat = n + alpha_ * (u - n);  // eq. (2)
      const Vec3 dir = n > 0 ? c / n : canonical_direction(h, level(), e);
      set(h, e, dir * n_hat);
    }
  }
  bool keeps(const Hierarchy& h, int e, const Vec3& p) const override {
    const int i = rank_[e];
    return plan_.quantizer[i].symbol_of(norm(wcv_for(h, level(), e, p))) == symbol(i);
  }
  int symbol(int i) const { return payload_[i % plan_.bits] ^ plan_.scramble[i]; }

 private:
  RobustPlan plan_;
  Bits payload_;
  double alpha_;
  std::vector<int> rank_;
};

}  // namespace

std::unique_ptr<LevelMarker> make_robust_marker(RobustPlan plan, const Bits& payload, double alpha) {
  return std::make_unique<RobustMarker>(std::move(plan), payload, alpha);
}

RobustExtraction extract_robust(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o,
                                const std::optional<Bits>& expected) {
  const RobustPlan p = plan_robust(h, bits, keys, o);
  RobustExtraction r;
  r.repetitions = p.repetitions;
  r.edges_used = p.used;
  r.delta = p.delta;
  std::vector<int> ones(bits, 0);
  std::vector<double> soft(bits, 0.0);
  const DetailLevel& d = h.details[p.level];
  for (int i = 0; i < p.used; ++i) {
    const double n = norm(d.wcv[p.order[i]]);
    const ScalarCosta& q = p.quantizer[i];
    const int sym = q.symbol_of(n) ^ p.scramble[i];
    ones[i % bits] += sym;
    // Signed confidence: distance to the decision boundary, positive when the vote is for 1.
    soft[i % bits] += (sym ? 1.0 : -1.0) * std::max(0.0, q.margin(n)) / (p.delta / 4);
  }
  r.bits.resize(bits);
  r.margins.resize(bits);
  r.soft.resize(bits);
  for (int b = 0; b < bits; ++b) {
    const int zeros = p.repetitions - ones[b];
    // Majority vote; a tied vote goes to the side with the larger summed confidence.
    r.bits[b] = ones[b] > zeros || (ones[b] == zeros && soft[b] > 0) ? 1 : 0;
    r.margins[b] = static_cast<double>(std::abs(ones[b] - zeros)) / p.repetitions;
    r.soft[b] = soft[b] / p.repetitions;
  }
  if (expected) {
    if (static_cast<int>(expected->size()) != bits)
      throw ParameterError("--expect-robust has " + std::to_string(expected->size()) + " bits, the payload " +
                           std::to_string(bits));
    r.correlation = normalized_correlation(r.bits, *expected);
    r.ber = bit_error_rate(r.bits, *expected);
  }
  return r;
}

}  // namespace hwm
