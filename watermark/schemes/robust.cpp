#include "schemes/robust.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/mesh_stats.h"
#include "schemes/edge_order.h"
#include "schemes/robust_coding.h"
#include "schemes/robust_internal.h"

namespace hwm {

const char* sync_name(RobustOptions::Sync s) { return s == RobustOptions::Sync::kLength ? "length" : "topology"; }

const char* ecc_name(RobustOptions::Ecc e) {
  switch (e) {
    case RobustOptions::Ecc::kNone: return "none";
    case RobustOptions::Ecc::kCheck: return "check";
    case RobustOptions::Ecc::kConv: return "conv";
    case RobustOptions::Ecc::kAuto: return "auto";
  }
  return "?";
}

RobustCode choose_robust_code(RobustOptions::Ecc e, int marked, int bits, int rings, bool need_check) {
  const int full = robust_coded_bits(bits, false), punctured = robust_coded_bits(bits, true);
  const bool one_copy = rings >= kOneCopyRings;
  if (e == RobustOptions::Ecc::kConv) return {e, marked < full};
  if (e != RobustOptions::Ecc::kAuto) return {e, false};
  if (marked >= 2 * full || (one_copy && marked >= full)) return {RobustOptions::Ecc::kConv, false};
  if (marked >= 2 * punctured || (one_copy && marked >= punctured)) return {RobustOptions::Ecc::kConv, true};
  if (need_check && marked >= full) return {RobustOptions::Ecc::kConv, false};
  if (need_check && marked >= punctured) return {RobustOptions::Ecc::kConv, true};
  return {RobustOptions::Ecc::kNone, false};
}

RobustOptions::Ecc resolve_ecc(RobustOptions::Ecc e, int marked, int bits, int rings) {
  return choose_robust_code(e, marked, bits, rings).ecc;
}

double robust_false_positive_bound(int hypotheses) { return hypotheses * std::ldexp(1.0, -kRobustCheckBits); }

RobustOptions paper_robust_mode(RobustOptions o) {
  o.sync = RobustOptions::Sync::kLength;
  o.ecc = RobustOptions::Ecc::kNone;
  o.soft = false;
  o.primitive = RobustOptions::Primitive::kNorm;
  o.unsmooth = 0;
  return o;
}

const char* primitive_name(RobustOptions::Primitive p) { return p == RobustOptions::Primitive::kSmoothed ? "smoothed" : "norm"; }

std::string robust_mode_name(const RobustOptions& o) {
  std::string s = std::string(sync_name(o.sync)) + " sync, ";
  s += o.ecc == RobustOptions::Ecc::kAuto    ? "soft decoding, convolutional code when the edges allow"
       : o.ecc == RobustOptions::Ecc::kConv  ? "convolutional code"
       : o.ecc == RobustOptions::Ecc::kCheck ? "keyed check, soft decoding"
       : o.soft                              ? "soft decoding"
                                             : "majority vote";
  if (o.primitive == RobustOptions::Primitive::kSmoothed) s += ", smoothed primitive";
  if (is_paper_mode(o)) s += " (paper)";
  return s;
}

namespace robust_detail {

// Rings of the smoothed primitive the options ask for on a hierarchy of `levels` levels (0: the norm).
int primitive_rings(int levels, const RobustOptions& o) {
  if (o.rings < -1) throw ParameterError("rings must be -1 (automatic) or at least 0");
  return o.primitive != RobustOptions::Primitive::kSmoothed ? 0
         : o.rings >= 0                                   ? o.rings
                                                          : auto_smoothing_rings(levels);
}
int primitive_rings(const Hierarchy& h, const RobustOptions& o) { return primitive_rings(h.num_levels(), o); }

}  // namespace robust_detail

using robust_detail::primitive_rings;

namespace {

// What the marked edges carry for `bits` payload bits under `code`.
int robust_symbols(const RobustCode& code, int bits) {
  return code.ecc == RobustOptions::Ecc::kConv    ? robust_coded_bits(bits, code.punctured)
         : code.ecc == RobustOptions::Ecc::kCheck ? bits + kRobustCheckBits
                                                  : bits;
}
}  // namespace

RobustCode robust_code_for(RobustOptions::Ecc e, int usable, int bits, int rings, int* used, bool need_check) {
  // A code's edges come in whole groups of R or of the paper's R = 64, whichever leaves more (the robust
  // frame is 72 bits for a 64-bit payload: groups of 72 left 144 of 192 edges), so that a coded
  // payload spends at least the distortion the paper's 64 bits do on the same level; without a code, whole
  // groups of R, each a copy of the payload.
  const int groups_of_r = usable / bits * bits;
  const int coded_used = std::max(groups_of_r, usable / kPaperRobustBits * kPaperRobustBits);
  const RobustCode code = choose_robust_code(e, coded_used, bits, rings, need_check);
  *used = code.ecc == RobustOptions::Ecc::kNone ? groups_of_r : coded_used;
  return code;
}

bool robust_fits(const Hierarchy& h, int level, int bits, const RobustOptions& o, bool checked) {
  if (level < 1 || level > h.num_levels() || bits < 1) return false;
  if (h.choice_gap[level] < Hierarchy::kAmbiguousGap) return false;
  int usable = static_cast<int>(h.details[level].edges.size());
  if (o.max_edges > 0) usable = std::min(usable, o.max_edges);
  int used = 0;
  const RobustCode code = robust_code_for(o.ecc, usable, bits, primitive_rings(level, o), &used, checked || o.framed);
  if (checked && code.ecc == RobustOptions::Ecc::kNone) return false;
  return used >= robust_symbols(code, bits);
}

RobustPlan plan_robust(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o, int seed_candidate,
                       int direction, std::shared_ptr<const SmoothedPrimitive> smooth, TraversalCache* traversals) {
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
  p.usable = p.edges;
  if (o.max_edges > 0 && o.max_edges < p.usable) p.usable = o.max_edges;
  // Every mode marks the paper's number of edges, whole groups of R (Algorithm 1), so that the modes spend
  // the same embedding distortion; with a code those edges carry the coded bits cyclically.
  const int rings = primitive_rings(h, o);
  const RobustCode code = robust_code_for(o.ecc, p.usable, bits, rings, &p.used, o.framed);
  p.ecc = code.ecc;
  p.punctured = code.punctured;
  p.symbols = robust_symbols(code, bits);
  p.check_key = keys.get(KeyId::kRob);
  if (p.used < p.symbols)
    throw ParameterError("robust payload of " + std::to_string(bits) + " bits" +
                         (p.ecc != RobustOptions::Ecc::kNone ? " (" + std::to_string(p.symbols) + " coded bits)" : std::string()) +
                         " does not fit: the coarsest level (" + std::to_string(p.level) + ") has " +
                         std::to_string(p.usable) + " usable edges" +
                         (p.used != p.usable ? ", " + std::to_string(p.used) + " in whole groups of " + std::to_string(bits) : std::string()) +
                         " (try a smaller payload, --ecc none, or --max-levels to stop the analysis at a finer level)");
  p.repetitions = p.used / p.symbols;
  p.l_av = mean_edge_length(h.levels[p.level].points, d.edges);
  p.delta = p.l_av / o.epsilon;
  if (rings > 0) {
    // The balls and gains depend on connectivity only, so a caller may pass those of the same hierarchy.
    p.smooth = smooth && smooth->rings() == rings ? std::move(smooth) : std::make_shared<const SmoothedPrimitive>(h, rings);
    // Balls that reach the ends' hat functions cancel the mark's own move: the gain falls with the rings and
    // turns negative past about twice the hat's reach (a negative step would never end the quantiser's
    // search; a tiny one makes the Jacobi steps diverge).
    if (!(p.smooth->mean_gain() >= kMinSmoothedGain)) {
      char gains[64];
      std::snprintf(gains, sizeof gains, "mean gain %.3g, under %.3g", p.smooth->mean_gain(), kMinSmoothedGain);
      throw ParameterError("--robust-rings " + std::to_string(rings) + " is too many at J = " +
                           std::to_string(p.level) + ": balls of " + std::to_string(rings) +
                           " rings reach the hat functions of the edges' ends (" + gains +
                           "), so the mark cannot move the primitive; a level-" + std::to_string(p.level) +
                           " WCV's hat reaches " + std::to_string(1 << std::min(p.level - 1, 30)) +
                           " dense edges: use fewer rings (-1, the automatic choice, gives " +
                           std::to_string(auto_smoothing_rings(p.level)) + ")");
    }
    p.delta *= p.smooth->mean_gain();
  }
  p.length_order = edges_by_length(h, p.level);
  p.order = p.length_order;
  if (o.sync == RobustOptions::Sync::kTopology) set_traversal_order(p, h, seed_candidate, direction, traversals);
  KeyedStream s(keys.get(KeyId::kRob));
  p.quantizer.resize(p.used);
  for (int i = 0; i < p.used; ++i)
    p.quantizer[i] = ScalarCosta{p.delta, 2, s.uniform(-p.delta / 4, p.delta / 4)};  // eq. (1)
  // A dither of +-Delta/4 alone lets a wrong key decode about 3/4 of the edges correctly, so each rank's
  // symbol is also XORed with a keyed bit (stream 1 of K_rob): with a wrong key the bits are random.
  KeyedStream scramble(keys.get(KeyId::kRob), 1);  // (streams 2 and 3 of K_rob: the interleaving, below)
  p.scramble.resize(p.used);
  for (int i = 0; i < p.used; ++i) p.scramble[i] = static_cast<std::uint8_t>(scramble.bit());
  p.slot.resize(p.used);
  if (p.ecc != RobustOptions::Ecc::kNone) {
    // Where the edges do not hold a whole number of copies, the symbols taken once more than the others are
    // spread over the codeword too (stream 3): taken in order they were its last ones, the check and the
    // tail, which then had one copy where the payload had two (a reading with every payload bit right and
    // the check wrong).
    const std::vector<int> perm = keyed_permutation(keys.get(KeyId::kRob), p.used, 2);
    const std::vector<int> spread = keyed_permutation(keys.get(KeyId::kRob), p.symbols, 3);
    for (int i = 0; i < p.used; ++i) p.slot[i] = spread[perm[i] % p.symbols];
  } else {
    for (int i = 0; i < p.used; ++i) p.slot[i] = i % p.symbols;
  }
  return p;
}

namespace {

class RobustMarker : public LevelMarker {
 public:
  RobustMarker(RobustPlan plan, const Bits& payload, double alpha)
      : plan_(std::move(plan)), alpha_(alpha), rank_(plan_.edges, -1) {
    code_ = plan_.ecc == RobustOptions::Ecc::kConv    ? encode_robust(payload, plan_.check_key, plan_.punctured)
            : plan_.ecc == RobustOptions::Ecc::kCheck ? append_robust_check(payload, plan_.check_key)
                                                      : payload;
    for (int i = 0; i < plan_.used; ++i) rank_[plan_.order[i]] = i;
  }
  int level() const override { return plan_.level; }
  bool marked(int e) const override { return rank_[e] >= 0; }
  void embed(Hierarchy& h) override {
    if (plan_.smooth) return embed_smoothed(h);
    for (int i = 0; i < plan_.used; ++i) {
      const int e = plan_.order[i];
      const Vec3 c = h.details[level()].wcv[e];
      const double n = norm(c);
      const double n_hat = plan_.quantizer[i].embed_towards(n, symbol(i), alpha_);  // eq. (2)
      const Vec3 dir = n > 0 ? c / n : canonical_direction(h, level(), e);
      set(h, e, dir * n_hat);
    }
  }
  bool keeps(const Hierarchy& h, int e, const Vec3& p) const override {
    // The smoothed primitive is a mean over many dense points; rounding one coordinate moves it by far
    // less than the quantiser's margin, and the dense points are not final yet at this level.
    if (plan_.smooth) return true;
    const int i = rank_[e];
    return plan_.quantizer[i].symbol_of(norm(wcv_for(h, level(), e, p))) == symbol(i);
  }
  int symbol(int i) const { return code_[plan_.slot[i]] ^ plan_.scramble[i]; }

 private:
  // Eq. (2) on |cbar|: each marked WCV moves along cbar; the moves are found together by Jacobi steps on
  // synthesised trial states, since a move also shifts the balls of the neighbouring edges. The trials are
  // synthesised in h itself (a copy of the hierarchy cost more than the steps at a million vertices): the
  // marked edges' WCVs and residuals are restored before the moves are set, and the finer levels' points
  // are left for the caller's synthesis.
  void embed_smoothed(Hierarchy& h) {
    const SmoothedPrimitive& sp = *plan_.smooth;
    const int L = level();
    // The primitive reads about half of level 0: the trials synthesise level 1 whole and only those points
    // of level 0 (as level 1's even points and edges; the caller synthesises level 0 whole afterwards).
    std::vector<int> even1, odd1;
    {
      const DetailLevel& d1 = h.details[1];
      std::vector<int> role(h.levels[0].points.size(), -1);  // even index, or -2 - edge
      for (size_t i = 0; i < d1.even.size(); ++i) role[d1.even[i]] = static_cast<int>(i);
      for (size_t e = 0; e < d1.odd.size(); ++e) role[d1.odd[e]] = -2 - static_cast<int>(e);
      for (int v : sp.dense_vertices()) {
        if (role[v] >= 0) even1.push_back(role[v]);
        else if (role[v] <= -2) odd1.push_back(-2 - role[v]);
      }
    }
    const auto trial = [&] {
      h.synthesize(L, 1);
      h.synthesize_points(1, even1, odd1);
    };
    trial();
    const int n = plan_.used;
    std::vector<Vec3> c0(n), r0(n), dir(n);
    std::vector<double> target(n), move(n, 0.0);
    const std::vector<Vec3> start = sp.vectors(h.levels[0].points);
    for (int i = 0; i < n; ++i) {
      const int e = plan_.order[i];
      c0[i] = h.details[L].wcv[e];
      r0[i] = h.details[L].residual[e];
      const Vec3 v = start[e];
      const double x = norm(v);
      target[i] = plan_.quantizer[i].embed_towards(x, symbol(i), alpha_);
      dir[i] = x > 0 ? v / x : canonical_direction(h, L, e);
    }
    for (int it = 0; it < kSmoothedIterations; ++it) {
      for (int i = 0; i < n; ++i) h.set_wcv(L, plan_.order[i], c0[i] + dir[i] * move[i]);
      trial();
      const std::vector<Vec3> now = sp.vectors(h.levels[0].points);
      for (int i = 0; i < n; ++i) {
        const int e = plan_.order[i];
        move[i] += (target[i] - norm(now[e])) / std::max(sp.gain(e), kMinSmoothedGain);
      }
    }
    for (int i = 0; i < n; ++i) {
      h.details[L].wcv[plan_.order[i]] = c0[i];
      h.details[L].residual[plan_.order[i]] = r0[i];
    }
    for (int i = 0; i < n; ++i) set(h, plan_.order[i], c0[i] + dir[i] * move[i]);
  }
  static constexpr int kSmoothedIterations = 8;

  RobustPlan plan_;
  Bits code_;  // the payload, or its coded bits
  double alpha_;
  std::vector<int> rank_;
};

}  // namespace

std::unique_ptr<LevelMarker> make_robust_marker(RobustPlan plan, const Bits& payload, double alpha) {
  return std::make_unique<RobustMarker>(std::move(plan), payload, alpha);
}

void set_traversal_order(RobustPlan& p, const Hierarchy& h, int seed_candidate, int direction,
                         TraversalCache* traversals) {
  if (seed_candidate < 0 || seed_candidate >= p.edges) throw ParameterError("no such seed candidate");
  p.seed = p.length_order[seed_candidate];
  p.seed_reversed = direction < 0 ? canonical_seed_reversed(h, p.level, p.seed) : direction == 1;
  p.order = traversals ? traversals->get(h, p.level, p.seed, p.seed_reversed)
                       : edges_by_traversal(h, p.level, p.seed, p.seed_reversed);
  if (p.usable < p.edges) {
    // With an edge cap, the longest edges are used, listed in traversal order.
    std::vector<std::uint8_t> keep(p.edges, 0);
    for (int i = 0; i < p.usable; ++i) keep[p.length_order[i]] = 1;
    std::vector<int> kept;
    for (int e : p.order)
      if (keep[e]) kept.push_back(e);
    p.order = std::move(kept);
  }
}

}  // namespace hwm
