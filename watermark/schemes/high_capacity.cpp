#include "schemes/high_capacity.h"

#include <gmp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/mesh_stats.h"
#include "schemes/edge_order.h"

namespace hwm {

namespace {

struct Mpz {
  mpz_t v;
  Mpz() { mpz_init(v); }
  ~Mpz() { mpz_clear(v); }
  Mpz(const Mpz&) = delete;
  Mpz& operator=(const Mpz&) = delete;
};

double residue(double n, double t, double p) {
  double r = std::fmod(n - t, p);
  if (r < 0) r += p;
  return r;
}

}  // namespace

int permutation_bits(int group) {
  Mpz f;
  mpz_fac_ui(f.v, static_cast<unsigned long>(group));
  return static_cast<int>(mpz_sizeinbase(f.v, 2)) - 1;  // floor(log2 G!) for G! >= 1
}

std::vector<int> unrank_permutation(const Bits& bits, int n) {
  Mpz x, f, q;
  for (std::uint8_t b : bits) {
    mpz_mul_2exp(x.v, x.v, 1);
    if (b) mpz_add_ui(x.v, x.v, 1);
  }
  std::vector<int> pool(n);
  std::iota(pool.begin(), pool.end(), 1);
  std::vector<int> perm;
  perm.reserve(n);
  for (int i = n - 1; i >= 0; --i) {
    mpz_fac_ui(f.v, static_cast<unsigned long>(i));
    mpz_fdiv_qr(q.v, x.v, x.v, f.v);
    const unsigned long k = mpz_get_ui(q.v);
    perm.push_back(pool[k]);
    pool.erase(pool.begin() + static_cast<long>(k));
  }
  return perm;
}

Bits rank_permutation(const std::vector<int>& perm, int bits, bool* in_range) {
  const int n = static_cast<int>(perm.size());
  Mpz x, f;
  std::vector<int> pool(n);
  std::iota(pool.begin(), pool.end(), 1);
  for (int i = 0; i < n; ++i) {
    const auto it = std::find(pool.begin(), pool.end(), perm[i]);
    const unsigned long k = static_cast<unsigned long>(it - pool.begin());
    pool.erase(it);
    mpz_fac_ui(f.v, static_cast<unsigned long>(n - 1 - i));
    mpz_addmul_ui(x.v, f.v, k);
  }
  if (in_range) *in_range = static_cast<long long>(mpz_sizeinbase(x.v, 2)) <= bits || mpz_sgn(x.v) == 0;
  Bits out(bits);
  for (int i = 0; i < bits; ++i) out[bits - 1 - i] = static_cast<std::uint8_t>(mpz_tstbit(x.v, static_cast<mp_bitcnt_t>(i)));
  return out;
}

int resolve_hc_level(const Hierarchy& h, const HighCapacityOptions& o, int levels) {
  const int J = levels >= 0 ? std::min(levels, h.num_levels()) : h.num_levels();
  // The paper's permutation code at the intermediate level J - 1; the coded scheme's step does not shrink with
  // the edges, so it takes the densest level it may, 2, where it has the most slots.
  const int H = o.level >= 0 ? o.level : o.scheme == HighCapacityOptions::Scheme::kPaper ? J - 1 : 2;
  if (J < 3) throw NotSemiregularError("the high-capacity mark needs J >= 3 levels (1 < H < J); this mesh has J = " + std::to_string(J));
  if (H <= 1 || H >= J)
    throw ParameterError("high-capacity level H = " + std::to_string(H) + " must satisfy 1 < H < J = " + std::to_string(J));
  return H;
}

const char* hc_scheme_name(HighCapacityOptions::Scheme s) {
  return s == HighCapacityOptions::Scheme::kPaper ? "paper" : "coded";
}

void check_high_capacity_options(const HighCapacityOptions& o) {
  if (o.group < 2 || o.group > 100000) throw ParameterError("G must be between 2 and 100000");
  if (!(o.epsilon > 0)) throw ParameterError("epsilon_hc must be positive");
  if (!(o.alpha > 0 && o.alpha <= 1)) throw ParameterError("alpha_hc must be in (0, 1]");
  if (!(o.step > 0 && o.step <= kCodedTopStep)) throw ParameterError("hc_step must be in (0, 0.02]");
  if (o.robustness != 0 && (o.robustness < 6 || o.robustness > 24))
    throw ParameterError("hc_robustness must be 0 (automatic) or from 6 to 24 bits");
}

HighCapacityPlan plan_high_capacity(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o) {
  if (o.group < 2 || o.group > 100000) throw ParameterError("G must be between 2 and 100000");
  if (!(o.epsilon > 0)) throw ParameterError("epsilon_hc must be positive");
  if (!(o.alpha > 0 && o.alpha <= 1)) throw ParameterError("alpha_hc must be in (0, 1]");
  HighCapacityPlan p;
  p.level = resolve_hc_level(h, o);
  p.group = o.group;
  const DetailLevel& d = h.details[p.level];
  p.edges = static_cast<int>(d.edges.size());
  p.groups = p.edges / p.group;
  p.bits_per_group = permutation_bits(p.group);
  p.capacity_bits = static_cast<long long>(p.groups) * p.bits_per_group;
  p.l_av = mean_edge_length(h.levels[p.level].points, d.edges);
  p.p = p.l_av / o.epsilon;
  p.order = edges_by_length(h, p.level);
  KeyedStream s(keys.get(KeyId::kHc));
  p.dither.resize(static_cast<size_t>(p.groups) * p.group);
  for (double& t : p.dither) t = s.uniform(0, p.p);
  return p;
}

namespace {

class HighCapacityMarker : public LevelMarker {
 public:
  HighCapacityMarker(HighCapacityPlan plan, Bits bits, double alpha)
      : plan_(std::move(plan)), alpha_(alpha), rank_(plan_.edges, -1) {
    const int groups_needed = static_cast<int>((bits.size() + plan_.bits_per_group - 1) / plan_.bits_per_group);
    target_.resize(static_cast<size_t>(groups_needed) * plan_.group);
    for (int g = 0; g < groups_needed; ++g) {
      Bits chunk(bits.begin() + static_cast<long>(g) * plan_.bits_per_group,
                 bits.begin() + static_cast<long>(std::min<size_t>(bits.size(), static_cast<size_t>(g + 1) * plan_.bits_per_group)));
      chunk.resize(plan_.bits_per_group, 0);
      const std::vector<int> perm = unrank_permutation(chunk, plan_.group);
      for (int i = 0; i < plan_.group; ++i) {
        const int r = g * plan_.group + i;
        target_[r] = perm[i] * plan_.p / (plan_.group + 1);  // eq. (3): order(i) p / (G + 1)
        rank_[plan_.order[r]] = r;
      }
    }
  }
  int level() const override { return plan_.level; }
  bool marked(int e) const override { return rank_[e] >= 0; }
  void embed(Hierarchy& h) override {
    for (size_t r = 0; r < target_.size(); ++r) {
      const int e = plan_.order[r];
      const Vec3 c = h.details[level()].wcv[e];
      const double n = norm(c);
      const double res = residue(n, plan_.dither[r], plan_.p);
      double n_hat = n + alpha_ * (target_[r] - res);  // eq. (3) with compensation (Algorithm 2 step 9)
      while (n_hat < 0) n_hat += plan_.p;
      const Vec3 dir = n > 0 ? c / n : canonical_direction(h, level(), e);
      set(h, e, dir * n_hat);
    }
  }
  bool keeps(const Hierarchy& h, int e, const Vec3& pt) const override {
    const int r = rank_[e];
    const double res = residue(norm(wcv_for(h, level(), e, pt)), plan_.dither[r], plan_.p);
    // Inside its own slot: the residue order of the group cannot change.
    return std::abs(res - target_[r]) < 0.5 * plan_.p / (plan_.group + 1);
  }

 private:
  HighCapacityPlan plan_;
  double alpha_;
  std::vector<int> rank_;
  std::vector<double> target_;
};

}  // namespace

std::unique_ptr<LevelMarker> make_high_capacity_marker(HighCapacityPlan plan, const std::vector<std::uint8_t>& payload,
                                                       const Keys& keys, double alpha) {
  const Bits framed = frame_payload(payload, keys.get(KeyId::kHc));
  if (static_cast<long long>(framed.size()) > plan.capacity_bits)
    throw ParameterError("high-capacity payload does not fit: " + std::to_string(payload.size()) + " bytes need " +
                         std::to_string(framed.size()) + " bits with its frame, but level " + std::to_string(plan.level) +
                         " holds " + std::to_string(plan.capacity_bits) + " bits (" + std::to_string(plan.groups) +
                         " groups of G = " + std::to_string(plan.group) + " x " + std::to_string(plan.bits_per_group) +
                         " bits)");
  return std::make_unique<HighCapacityMarker>(std::move(plan), framed, alpha);
}

namespace {

// The largest bounding-box side and the mean centroid distance of the finest points (what the attacks scale by).
std::pair<double, double> extent_and_size(const std::vector<Vec3>& pts) {
  const BoundingBox b = bounding_box(pts);
  const Vec3 side = b.max - b.min;
  return {std::max({side.x, side.y, side.z}), mean_distance_to_center(pts)};
}

HighCapacityExtraction extract_paper(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o);

}  // namespace

std::unique_ptr<LevelMarker> make_hc_marker(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o,
                                            const std::vector<std::uint8_t>& payload, HighCapacityEmbedding* report) {
  HighCapacityEmbedding r;
  r.scheme = o.scheme;
  std::unique_ptr<LevelMarker> marker;
  if (o.scheme == HighCapacityOptions::Scheme::kPaper) {
    HighCapacityPlan plan = plan_high_capacity(h, keys, o);
    r.level = plan.level;
    r.group = plan.group;
    r.capacity_bits = plan.capacity_bits;
    r.used_bits = static_cast<long long>(payload.size()) * 8 + kFrameOverheadBits;
    r.groups_used = static_cast<int>((r.used_bits + plan.bits_per_group - 1) / plan.bits_per_group);
    marker = make_high_capacity_marker(std::move(plan), payload, keys, o.alpha);
  } else {
    check_high_capacity_options(o);
    CodedPlan plan = plan_coded(h, keys, resolve_hc_level(h, o));
    const int slots = plan.edges;
    CodedLayout l = coded_layout(slots, static_cast<int>(payload.size()));
    const auto [extent, size] = extent_and_size(h.levels[0].points);
    const int target = o.robustness ? o.robustness : kHcDefaultTarget, cap = coded_min_index(o.step);
    r.target_met = choose_step(l, plan.step, target, extent, cap);
    r.level = plan.level;
    r.coefficients = slots;
    r.max_step = plan.step * coded_step_factor(cap);
    r.step = plan.step * coded_step_factor(l.step_index);
    r.target_bits = target;
    r.compensation = l.compensation;
    r.capacity_bits = 8LL * (o.robustness ? coded_capacity_at(slots, plan.step, o.robustness, extent, cap)
                                          : coded_capacity_bytes(slots));
    r.used_bits = 8LL * static_cast<long long>(payload.size());
    r.symbol_bits = l.symbol_bits;
    r.copies = l.min_copies;
    r.codewords = static_cast<int>(l.data_bytes.size());
    r.survives = coded_survival(l, plan.step, size, extent);
    if (o.robustness && l.fits && !r.target_met)
      throw ParameterError("high-capacity payload of " + std::to_string(payload.size()) + " bytes would not survive " +
                           std::to_string(o.robustness) + "-bit quantisation at level " + std::to_string(plan.level) +
                           " even at the largest step: " + std::to_string(r.capacity_bits / 8) +
                           " bytes do (--hc-robustness " + std::to_string(o.robustness) +
                           "); use a shorter text, fewer bits of robustness or a larger --hc-step");
    marker = make_coded_marker(std::move(plan), payload, keys, l.step_index, l.compensation);
  }
  if (report) *report = r;
  return marker;
}

long long hc_capacity_bits(const Hierarchy& h, const HighCapacityOptions& o, int level) {
  const int edges = static_cast<int>(h.details[level].edges.size());
  if (o.scheme == HighCapacityOptions::Scheme::kPaper)
    return static_cast<long long>(edges / o.group) * permutation_bits(o.group);
  if (o.robustness == 0) return 8LL * coded_capacity_bytes(edges);
  return 8LL * coded_capacity_at(edges, coded_step(h, level, kCodedTopStep), o.robustness,
                                 extent_and_size(h.levels[0].points).first, coded_min_index(o.step));
}

std::vector<HcTradeoff> hc_tradeoff(const Hierarchy& h, const HighCapacityOptions& o) {
  std::vector<HcTradeoff> t;
  const auto [extent, size] = extent_and_size(h.levels[0].points);
  for (int H = 2; H < h.num_levels(); ++H) {
    HcTradeoff r;
    r.level = H;
    r.edges = static_cast<int>(h.details[H].edges.size());
    r.paper_bits = static_cast<long long>(r.edges / o.group) * permutation_bits(o.group);
    r.coded_bytes = coded_capacity_bytes(r.edges);
    const double step = coded_step(h, H, kCodedTopStep);
    const int cap = coded_min_index(o.step);
    for (int b : kTradeoffBits) r.bytes_at.push_back(coded_capacity_at(r.edges, step, b, extent, cap));
    CodedLayout l = coded_layout(r.edges, 64);
    choose_step(l, step, kHcDefaultTarget, extent, cap);
    r.text64 = coded_survival(l, step, size, extent);
    t.push_back(r);
  }
  return t;
}

HighCapacityExtraction extract_high_capacity(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o) {
  if (o.scheme == HighCapacityOptions::Scheme::kPaper) return extract_paper(h, keys, o);
  check_high_capacity_options(o);
  HighCapacityExtraction x;
  x.level = resolve_hc_level(h, o);
  const CodedReading r = extract_coded(h, keys, x.level);
  x.payload = r.payload;
  x.capacity_bits = r.capacity_bits;
  x.hypotheses = r.hypotheses;
  x.seed_candidate = r.seed_candidate;
  x.symbol_bits = r.symbol_bits;
  x.copies = r.copies;
  x.corrected_bytes = r.corrected_bytes;
  x.erased_bytes = r.erased_bytes;
  x.step_index = r.step_index;
  x.false_positive_bound = std::ldexp(static_cast<double>(r.hypotheses), -64);
  return x;
}

namespace {

HighCapacityExtraction extract_paper(const Hierarchy& h, const Keys& keys, const HighCapacityOptions& o) {
  const HighCapacityPlan p = plan_high_capacity(h, keys, o);
  HighCapacityExtraction x;
  x.scheme = HighCapacityOptions::Scheme::kPaper;
  x.hypotheses = 1;
  x.false_positive_bound = std::ldexp(1.0, -32);
  x.level = p.level;
  x.capacity_bits = p.capacity_bits;
  const DetailLevel& d = h.details[p.level];
  Bits bits;
  std::vector<std::pair<double, int>> res(p.group);
  std::vector<int> perm(p.group);
  long long need = kFrameOverheadBits;
  for (int g = 0; g < p.groups && static_cast<long long>(bits.size()) < need; ++g) {
    for (int i = 0; i < p.group; ++i) {
      const int r = g * p.group + i;
      res[i] = {residue(norm(d.wcv[p.order[r]]), p.dither[r], p.p), i};
    }
    std::sort(res.begin(), res.end());  // ascending residue, ties by position
    for (int k = 0; k < p.group; ++k) perm[res[k].second] = k + 1;
    bool in_range = true;
    const Bits chunk = rank_permutation(perm, p.bits_per_group, &in_range);
    if (!in_range) ++x.invalid_groups;
    bits.insert(bits.end(), chunk.begin(), chunk.end());
    ++x.groups_read;
    if (bits.size() >= 32 && need == kFrameOverheadBits) {
      std::uint64_t n = 0;
      for (int k = 0; k < 32; ++k) n = (n << 1) | bits[k];
      need = std::min<long long>(p.capacity_bits, kFrameOverheadBits + 8 * static_cast<long long>(n));
    }
  }
  x.payload = unframe_payload(bits, keys.get(KeyId::kHc));
  return x;
}

}  // namespace

}  // namespace hwm
