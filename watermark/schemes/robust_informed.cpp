// The robust mark read on a suspect resampled at the reference's vertices (informed extraction,
// docs/informed.md): the hat fit's reading of the reference's primitive, and its decoding with the erased edges.
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/laplacian.h"
#include "schemes/robust.h"
#include "schemes/robust_coding.h"
#include "schemes/robust_internal.h"
#include "wavelet/hat_fit.h"

namespace hwm {

using robust_detail::decode_plan;
using robust_detail::primitive_rings;
using robust_detail::primitive_values;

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
