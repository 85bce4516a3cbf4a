#include "schemes/robust.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "attacks/attacks.h"
#include "core/mesh_stats.h"
#include "schemes/edge_order.h"
#include "schemes/robust_coding.h"
#include "wavelet/hat_fit.h"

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

namespace {
// Rings of the smoothed primitive the options ask for on a hierarchy of `levels` levels (0: the norm).
int primitive_rings(int levels, const RobustOptions& o) {
  if (o.rings < -1) throw ParameterError("rings must be -1 (automatic) or at least 0");
  return o.primitive != RobustOptions::Primitive::kSmoothed ? 0
         : o.rings >= 0                                   ? o.rings
                                                          : auto_smoothing_rings(levels);
}
int primitive_rings(const Hierarchy& h, const RobustOptions& o) { return primitive_rings(h.num_levels(), o); }

// What the marked edges carry for `bits` payload bits under `code`.
int robust_symbols(const RobustCode& code, int bits) {
  return code.ecc == RobustOptions::Ecc::kConv    ? robust_coded_bits(bits, code.punctured)
         : code.ecc == RobustOptions::Ecc::kCheck ? bits + kRobustCheckBits
                                                  : bits;
}
}  // namespace

RobustCode robust_code_for(RobustOptions::Ecc e, int usable, int bits, int rings, int* used, bool need_check) {
  // A code's edges come in whole groups of R or of the paper's R = 64, whichever leaves more (the robust
  // frame is 72 bits for a 64-bit payload, issue 37: groups of 72 left 144 of 192 edges), so that a coded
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
    // the check wrong, issue 40).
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

namespace {

// What the quantiser reads per coarsest edge: |c|, or |cbar| with the smoothed primitive. The same for every
// synchronisation hypothesis, which only reorders the edges.
std::vector<double> primitive_values(const Hierarchy& h, const RobustPlan& p) {
  std::vector<double> v;
  if (p.smooth)
    for (const Vec3& c : p.smooth->vectors(h.levels[0].points)) v.push_back(norm(c));
  else
    for (const Vec3& c : h.details[p.level].wcv) v.push_back(norm(c));
  return v;
}

// Decodes one plan (one synchronisation hypothesis) from the edges' primitive values.
// `erased` (per edge, optional): edges that read nothing (informed extraction).
RobustExtraction decode_plan(const std::vector<double>& value, const RobustPlan& p, const RobustOptions& o,
                             const std::vector<std::uint8_t>* erased = nullptr) {
  RobustExtraction r;
  r.hypotheses = 1;
  r.repetitions = p.repetitions;
  r.edges_used = p.used;
  r.delta = p.delta;
  const int n = p.symbols;
  const int bits = p.bits;
  std::vector<int> ones(n, 0), count(n, 0);
  std::vector<double> soft(n, 0.0);
  for (int i = 0; i < p.used; ++i) {
    if (erased && (*erased)[p.order[i]]) {
      ++r.erased_edges;
      continue;
    }
    const double norm_c = value[p.order[i]];
    const ScalarCosta& q = p.quantizer[i];
    const int sym = q.symbol_of(norm_c) ^ p.scramble[i];
    const int j = p.slot[i];
    ones[j] += sym;
    ++count[j];
    // Signed confidence: distance to the decision boundary, positive when the edge votes for 1.
    soft[j] += (sym ? 1.0 : -1.0) * std::max(0.0, q.margin(norm_c)) / (p.delta / 4);
  }
  r.bits.resize(bits);
  r.margins.resize(bits);
  r.soft.resize(bits);
  r.bits_read = bits;
  if (p.ecc != RobustOptions::Ecc::kConv && r.erased_edges > 0) {  // the Viterbi decoder fills every payload bit
    for (int b = 0; b < bits; ++b) r.bit_read.push_back(count[b] > 0);
    r.bits_read = static_cast<int>(std::count(r.bit_read.begin(), r.bit_read.end(), 1));
  }
  if (p.ecc == RobustOptions::Ecc::kCheck) {
    Bits message(n);
    for (int j = 0; j < n; ++j) message[j] = soft[j] > 0 ? 1 : 0;
    r.bits.assign(message.begin(), message.begin() + bits);
    r.checked = true;
    r.intact = append_robust_check(r.bits, p.check_key) == message;
    double score = 0;
    for (int b = 0; b < bits; ++b) {
      r.soft[b] = soft[b] / std::max(1, count[b]);
      r.margins[b] = static_cast<double>(std::abs(2 * ones[b] - count[b])) / std::max(1, count[b]);
    }
    for (int j = 0; j < n; ++j) score += std::abs(soft[j]) / std::max(1, count[j]);
    r.score = score / n;
    return r;
  }
  if (p.ecc == RobustOptions::Ecc::kConv) {
    const RobustDecoded dec = decode_robust(soft, bits, p.check_key, p.punctured);
    r.bits = dec.payload;
    r.checked = true;
    r.intact = dec.intact;
    r.punctured = p.punctured;
    r.score = dec.score;
    // Per payload bit: the agreement of the two coded bits it enters first with the re-encoded codeword
    // (at the rate 1/2 positions; a bit the puncturing did not send counts nothing).
    const Bits code = encode_robust(r.bits, p.check_key, false);
    const std::vector<double> full = depuncture_robust(soft, bits, p.punctured);
    for (int b = 0; b < bits; ++b) {
      double agree = 0, total = 0;
      for (int k : {2 * b, 2 * b + 1}) {
        agree += (code[k] ? 1.0 : -1.0) * full[k];
        total += std::abs(full[k]);
      }
      r.soft[b] = total > 0 ? agree / total : 0;
      r.margins[b] = std::abs(r.soft[b]);
    }
    return r;
  }
  double score = 0;
  for (int b = 0; b < bits; ++b) {
    const int zeros = count[b] - ones[b];
    if (o.soft) r.bits[b] = soft[b] > 0 ? 1 : 0;
    else  // the paper: majority vote; a tied vote goes to the side with the larger summed confidence
      r.bits[b] = ones[b] > zeros || (ones[b] == zeros && soft[b] > 0) ? 1 : 0;
    r.margins[b] = static_cast<double>(std::abs(ones[b] - zeros)) / std::max(1, count[b]);
    r.soft[b] = soft[b] / std::max(1, count[b]);
    score += std::abs(r.soft[b]);
  }
  r.score = score / bits;
  return r;
}

// One geometry: every synchronisation hypothesis. `smooth`: the smoothed primitive's balls, when known.
RobustExtraction extract_geometry(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o,
                                  std::shared_ptr<const SmoothedPrimitive>* smooth, TraversalCache* traversals) {
  RobustExtraction r;
  if (o.sync == RobustOptions::Sync::kLength) {
    const RobustPlan plan = plan_robust(h, bits, keys, o, 0, -1, *smooth);
    *smooth = plan.smooth;
    r = decode_plan(primitive_values(h, plan), plan, o);
  } else {
    // Try the longest edges in both directions; keep the first whose check passes, else the best score.
    const int candidates = std::max(1, std::min(o.seed_candidates, static_cast<int>(h.details[h.num_levels()].edges.size())));
    // One plan (edge sort, dithers, scrambling); each hypothesis only changes the order.
    RobustPlan plan = plan_robust(h, bits, keys, o, 0, 0, *smooth, traversals);
    *smooth = plan.smooth;
    const std::vector<double> value = primitive_values(h, plan);
    bool have = false;
    int tried = 0;
    for (int c = 0; c < candidates && !(have && r.intact); ++c)
      for (int dir = 0; dir < 2; ++dir) {
        set_traversal_order(plan, h, c, dir, traversals);
        RobustExtraction x = decode_plan(value, plan, o);
        x.seed_candidate = c;
        ++tried;
        if (!have || (x.intact && !r.intact) || (x.intact == r.intact && x.score > r.score)) r = std::move(x), have = true;
        if (r.intact) break;
      }
    r.hypotheses = tried;  // every hypothesis decoded counts for the false-positive bound, not only the one kept
  }
  return r;
}

}  // namespace

namespace {
// One reading per job (a payload length and a key) of the same mesh: each geometry (the mesh, then with 1, 2,
// ... smoothing iterations undone) depends on the mesh alone, so it is computed once for every job still
// pending. A job stays pending while its payload has a check that does not verify; with `first_stops_all`
// the first job to verify ends the search for all (the lengths of one key: only one can be the mark).
struct ReadJob {
  int bits = 0;
  const Keys* keys = nullptr;
};
std::vector<RobustExtraction> extract_jobs(const Hierarchy& h, const std::vector<ReadJob>& jobs, const RobustOptions& o,
                                           const Progress& progress, bool first_stops_all) {
  if (o.unsmooth < 0) throw ParameterError("unsmooth must not be negative");
  std::vector<RobustExtraction> out(jobs.size());
  if (jobs.empty()) return out;
  std::shared_ptr<const SmoothedPrimitive> smooth;  // connectivity only: the same for every job and geometry
  TraversalCache traversals;                        // the same
  out[0] = extract_geometry(h, jobs[0].bits, *jobs[0].keys, o, &smooth, &traversals);
  tbb::parallel_for(size_t{1}, jobs.size(), [&](size_t k) {
    std::shared_ptr<const SmoothedPrimitive> s = smooth;
    out[k] = extract_geometry(h, jobs[k].bits, *jobs[k].keys, o, &s, &traversals);
  });
  const auto any_intact = [&] {
    return std::any_of(out.begin(), out.end(), [](const RobustExtraction& x) { return x.intact; });
  };
  std::vector<size_t> pending;
  for (size_t k = 0; k < jobs.size(); ++k)
    if (out[k].checked && !out[k].intact && o.unsmooth > 0) pending.push_back(k);
  if (pending.empty() || (first_stops_all && any_intact())) return out;
  // Smoothing hypotheses: undo one more iteration at a time; only a payload that verifies is taken.
  const SmoothingInverse inverse(h.levels[0].faces, static_cast<int>(h.levels[0].points.size()), o.unsmooth_lambda);
  Hierarchy work = h;
  std::vector<Vec3> points = h.levels[0].points;
  for (int n = 1; n <= o.unsmooth && !pending.empty(); ++n) {
    progress.check();
    inverse.undo_step(points);
    work.reanalyze(points);
    tbb::parallel_for(size_t{0}, pending.size(), [&](size_t i) {
      const size_t k = pending[i];
      std::shared_ptr<const SmoothedPrimitive> s = smooth;
      RobustExtraction x = extract_geometry(work, jobs[k].bits, *jobs[k].keys, o, &s, &traversals);
      const int hypotheses = out[k].hypotheses + x.hypotheses;
      if (x.intact) {
        x.smoothing_undone = n;
        out[k] = std::move(x);
      }
      out[k].hypotheses = hypotheses;
    });
    if (first_stops_all && any_intact()) break;
    std::vector<size_t> still;
    for (size_t k : pending)
      if (!out[k].intact) still.push_back(k);
    pending = std::move(still);
  }
  return out;
}
}  // namespace

std::vector<RobustExtraction> extract_robust_keys(const Hierarchy& h, int bits, const std::vector<Keys>& keys,
                                                  const RobustOptions& o, const Progress& progress) {
  std::vector<ReadJob> jobs;
  for (const Keys& k : keys) jobs.push_back({bits, &k});
  return extract_jobs(h, jobs, o, progress, false);
}

std::vector<RobustExtraction> extract_robust_lengths(const Hierarchy& h, const std::vector<int>& lengths,
                                                     const Keys& keys, const RobustOptions& o,
                                                     const Progress& progress) {
  std::vector<ReadJob> jobs;
  for (int bits : lengths) jobs.push_back({bits, &keys});
  return extract_jobs(h, jobs, o, progress, true);
}

std::vector<int> robust_frame_lengths(const Hierarchy& h, const RobustOptions& o, const std::optional<Bits>& expected) {
  const int J = h.num_levels();
  std::vector<int> out;
  if (expected) {
    const int f = robust_frame_bits(static_cast<int>(expected->size()));
    if (robust_fits(h, J, f, o, true)) out.push_back(f);
    return out;
  }
  for (int f : kRobustFrameBits)
    if (robust_fits(h, J, f, o, true)) out.push_back(f);
  return out;
}

RobustExtraction finish_framed_reading(std::vector<RobustExtraction> per_length, const std::vector<int>& lengths,
                                       const std::optional<Bits>& expected) {
  if (per_length.empty() || per_length.size() != lengths.size())
    throw ParameterError("no robust frame length was read");
  size_t pick = 0;
  int hypotheses = 0;
  for (size_t i = 0; i < per_length.size(); ++i) {
    hypotheses += per_length[i].hypotheses;
    const RobustExtraction& a = per_length[i];
    const RobustExtraction& b = per_length[pick];
    if ((a.intact && !b.intact) || (a.intact == b.intact && !b.intact && a.score > b.score)) pick = i;
  }
  RobustExtraction r = std::move(per_length[pick]);
  r.hypotheses = hypotheses;
  r.frame_bits = lengths[pick];
  const Bits frame = r.bits;
  if (r.intact) {
    const RobustUnframed u = unframe_robust(frame);
    if (u.valid) {
      r.bits = u.payload;
      r.text = u.kind == RobustKind::kText;
    } else {
      r.intact = false;
      r.frame_problem = u.problem;
    }
  }
  if (expected) {
    // The payload's place in the frame, whatever the header reads.
    const size_t n = expected->size();
    Bits got, want;
    for (size_t b = 0; b < n && kRobustHeaderBits + b < frame.size(); ++b) {
      const size_t at = kRobustHeaderBits + b;
      if (!r.bit_read.empty() && !r.bit_read[at]) continue;
      got.push_back(frame[at]);
      want.push_back((*expected)[b]);
    }
    r.correlation = got.empty() ? 0.0 : normalized_correlation(got, want);
    r.ber = got.empty() ? 0.5 : bit_error_rate(got, want);
    if (!r.intact) r.bits.assign(frame.begin() + kRobustHeaderBits, frame.begin() + kRobustHeaderBits + n);
  }
  return r;
}

RobustExtraction extract_robust(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o,
                                const std::optional<Bits>& expected, const Progress& progress) {
  if (expected && static_cast<int>(expected->size()) != bits)
    throw ParameterError("--expect-robust has " + std::to_string(expected->size()) + " bits, the payload " +
                         std::to_string(bits));
  RobustExtraction r = std::move(extract_robust_keys(h, bits, {keys}, o, progress)[0]);
  if (expected) {
    r.correlation = normalized_correlation(r.bits, *expected);
    r.ber = bit_error_rate(r.bits, *expected);
  }
  return r;
}

namespace {

// Correlation and BER over the payload bits some edge read (all of them when none is erased).
void compare_read_bits(RobustExtraction& r, const Bits& expected) {
  Bits got, want;
  for (size_t b = 0; b < expected.size(); ++b)
    if (r.bit_read.empty() || r.bit_read[b]) got.push_back(r.bits[b]), want.push_back(expected[b]);
  if (got.empty()) return;
  r.correlation = normalized_correlation(got, want);
  r.ber = bit_error_rate(got, want);
}

}  // namespace

InformedReading fit_informed_reading(const Hierarchy& reference, const std::vector<Vec3>& points,
                                     const std::vector<std::uint8_t>& erased, const RobustOptions& o,
                                     const FitVariant& variant) {
  if (reference.num_levels() < 1) throw NotSemiregularError("the robust mark needs at least one subdivision level");
  if (points.size() != reference.levels[0].points.size() || erased.size() != points.size())
    throw ParameterError("the resampled points do not match the reference's vertices");
  InformedReading reading;
  const int L = reference.num_levels();
  const int rings = primitive_rings(reference, o);
  if (rings > 0) reading.smooth = std::make_shared<const SmoothedPrimitive>(reference, rings);
  // The marker moves each coarsest WCV along its primitive's direction (cbar, or c): those directions, from the
  // reference, are the same with or without the mark, since the mark moves along them.
  const std::vector<Vec3> primitive = reading.smooth ? reading.smooth->vectors(reference.levels[0].points) : reference.details[L].wcv;
  std::vector<Vec3> direction(primitive.size());
  for (size_t e = 0; e < primitive.size(); ++e) {
    const double n = norm(primitive[e]);
    direction[e] = n > 0 ? primitive[e] / n : canonical_direction(reference, L, static_cast<int>(e));
  }
  const std::vector<Vec3> normal = vertex_normals(reference.levels[0].points, reference.levels[0].faces);
  std::vector<double> offset(points.size());
  std::vector<std::uint8_t> observed(points.size());
  for (size_t v = 0; v < points.size(); ++v) {
    observed[v] = !erased[v];
    offset[v] = observed[v] ? dot(normal[v], points[v] - reference.levels[0].points[v]) : 0.0;
  }
  // The operator's bias (wavelet/hat_fit.h): the mean curvature, smoothed over `curvature_passes` rings, and
  // a constant, fitted beside the moves.
  // The operator's bias (wavelet/hat_fit.h): the mean curvature smoothed over each of the variant's pass
  // counts, and a constant, fitted beside the moves.
  std::vector<std::vector<double>> nuisance;
  if (!variant.curvature_scales.empty()) {
    std::vector<double> H = mean_curvature(reference.levels[0].points, reference.levels[0].faces);
    int done = 0;
    for (int target : variant.curvature_scales) {
      for (; done < target; ++done) {
        std::vector<double> sum(H.size(), 0.0), count(H.size(), 0.0);
        for (const Tri& f : reference.levels[0].faces)
          for (int k = 0; k < 3; ++k) sum[f[k]] += H[f[(k + 1) % 3]] + H[f[(k + 2) % 3]], count[f[k]] += 2;
        for (size_t v = 0; v < H.size(); ++v) H[v] = (H[v] + sum[v] / std::max(1.0, count[v])) / 2;
      }
      nuisance.push_back(H);
    }
    nuisance.emplace_back(points.size(), 1.0);
  }
  HatFit fit = fit_coarsest_moves(reference, direction, offset, observed, 0.5, nuisance, variant.robust_passes);
  reading.points = std::move(fit.points);
  reading.erased_edges = std::move(fit.erased);
  reading.residual_rms = fit.residual_rms;
  Hierarchy work = reference;
  work.reanalyze(reading.points);
  RobustPlan shape;  // primitive_values reads only the level and the smoothed primitive
  shape.level = L;
  shape.smooth = reading.smooth;
  reading.values = primitive_values(work, shape);
  return reading;
}

RobustExtraction extract_robust_informed(const Hierarchy& reference, const std::vector<Vec3>& points,
                                         const std::vector<std::uint8_t>& erased, int bits, const Keys& keys,
                                         const RobustOptions& o, const std::optional<Bits>& expected) {
  return extract_robust_informed(reference, fit_informed_reading(reference, points, erased, o), bits, keys, o, expected);
}

RobustExtraction extract_robust_informed(const Hierarchy& reference, const InformedReading& reading, int bits,
                                         const Keys& keys, const RobustOptions& o, const std::optional<Bits>& expected) {
  if (expected && static_cast<int>(expected->size()) != bits)
    throw ParameterError("--expect-robust has " + std::to_string(expected->size()) + " bits, the payload " +
                         std::to_string(bits));
  if (o.unsmooth < 0) throw ParameterError("unsmooth must not be negative");
  if (reading.points.size() != reference.levels[0].points.size())
    throw ParameterError("the informed reading does not belong to this reference");
  // The embedding's own plan: seed candidate 0 in its canonical direction, on the reference's coarsest level.
  const RobustPlan plan = plan_robust(reference, bits, keys, o, 0, -1, reading.smooth);
  const std::vector<std::uint8_t>& lost = reading.erased_edges;
  RobustExtraction r = decode_plan(reading.values, plan, o, &lost);
  r.seed_candidate = o.sync == RobustOptions::Sync::kTopology ? 0 : -1;
  int hypotheses = 1;
  if (r.checked && !r.intact && o.unsmooth > 0) {
    const SmoothingInverse inverse(reference.levels[0].faces, static_cast<int>(reading.points.size()), o.unsmooth_lambda);
    Hierarchy work = reference;
    std::vector<Vec3> p = reading.points;
    for (int n = 1; n <= o.unsmooth; ++n) {
      inverse.undo_step(p);
      work.reanalyze(p);
      RobustExtraction x = decode_plan(primitive_values(work, plan), plan, o, &lost);
      ++hypotheses;
      if (x.intact) {
        x.smoothing_undone = n;
        x.seed_candidate = r.seed_candidate;
        r = std::move(x);
        break;
      }
    }
  }
  r.hypotheses = hypotheses;
  if (expected) {
    compare_read_bits(r, *expected);
  }
  return r;
}

}  // namespace hwm
