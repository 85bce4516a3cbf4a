#include "informed/informed.h"

#include <cstdio>

#include "core/stopwatch.h"

#include "core/error.h"

namespace hwm {

namespace {
std::string percent(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2g%%", 100 * x);
  return b;
}
}  // namespace

std::string mismatch_message(const Registration& r, const InformedOptions& o) {
  if (r.rms_residual > o.max_residual)
    return "the suspect does not match the reference: RMS residual " + percent(r.rms_residual) +
           " of the diagonal after alignment (at most " + percent(o.max_residual) + " for a match)";
  if (r.overlap < o.min_overlap)
    return "the suspect does not match the reference: only " + percent(r.overlap) +
           " of its vertices lie on the reference surface after alignment (at least " + percent(o.min_overlap) +
           " for a match)";
  return {};
}

InformedExtraction extract_informed(const Mesh& suspect, const Mesh& reference, const Hierarchy& reference_h,
                                    const Keys& keys, const WatermarkParams& params, int robust_bits,
                                    const std::optional<Bits>& expected, const InformedOptions& options,
                                    Progress& progress) {
  if (reference_h.levels.empty() || reference_h.levels[0].points.size() != reference.points.size())
    throw ParameterError("the reference hierarchy does not belong to the reference mesh");
  InformedExtraction x;
  x.levels = reference_h.num_levels();
  Clock::time_point t = Clock::now();
  auto lap = [&t] {
    const double ms = ms_since(t);
    t = Clock::now();
    return ms;
  };
  x.registration = register_to_reference(suspect, reference, options.registration, progress);
  x.registration_ms = lap();
  x.mismatch = mismatch_message(x.registration, options);
  if (!x.mismatch.empty()) return x;
  x.matched = true;
  Mesh aligned = suspect;
  for (Vec3& p : aligned.points) p = x.registration.transform.apply(p);
  x.resampling = resample_at_reference(aligned, reference, options.bound * x.registration.diagonal);
  x.resampling_ms = lap();
  progress.check();
  try {
    x.robust = extract_robust_informed(reference_h, x.resampling.points, x.resampling.erased, robust_bits, keys,
                                       params.robust, expected);
  } catch (const ParameterError& e) {
    x.robust_error = e.what();
  } catch (const NotSemiregularError& e) {
    x.robust_error = e.what();
  }
  x.detection_ms = lap();
  return x;
}

}  // namespace hwm
