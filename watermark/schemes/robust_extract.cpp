// The robust mark's blind extraction (robust.h): the quantiser's reading of one plan, every synchronisation
// hypothesis of one geometry, the smoothing hypotheses, the frame lengths and keys read together.
#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/laplacian.h"
#include "schemes/edge_order.h"
#include "schemes/robust.h"
#include "schemes/robust_coding.h"
#include "schemes/robust_internal.h"

namespace hwm {

namespace robust_detail {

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
                             const std::vector<std::uint8_t>* erased) {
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
  double agreeing = 0, pairs = 0;
  for (int j = 0; j < n; ++j) {
    const double c = count[j], o = ones[j];
    pairs += c * (c - 1) / 2;
    agreeing += o * (o - 1) / 2 + (c - o) * (c - o - 1) / 2;
  }
  r.copy_pairs = static_cast<int>(pairs);
  r.copy_agreement = pairs > 0 ? agreeing / pairs : 0;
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

}  // namespace robust_detail

using robust_detail::decode_plan;
using robust_detail::primitive_rings;
using robust_detail::primitive_values;

namespace {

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

}  // namespace hwm
