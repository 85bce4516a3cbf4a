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
    if (robust_bits > 0) {
      x.robust = extract_robust_informed(reference_h, x.resampling.points, x.resampling.erased, robust_bits, keys,
                                         params.robust, expected);
    } else {
      // Framed (issue 37): with max levels automatic, the reference read at J, J - 1, ... until the payload
      // verifies; the fit depends on no length, so each J's reading serves every frame length.
      // When the reference is the watermarked copy it tells J and the frame's length: read blind, its own mark
      // verifies at the first hypothesis, and the suspect is then read at that J and length only, which keeps
      // the suspect's bound at one reading's (docs/informed.md). Otherwise every J and length is tried.
      RobustOptions ro = params.robust;
      ro.framed = true;
      Hierarchy at = reference_h;
      int deepest = reference_h.num_levels();
      int lowest = params.max_levels >= 0 ? deepest : 1;
      std::optional<int> known_length;
      {
        const Extraction own = extract_robust_at_any_level(reference_h, keys, params, 0, expected, progress);
        if (own.robust && own.robust->intact && own.robust->frame_bits > 0) {
          if (own.levels < deepest) at.truncate(own.levels);
          deepest = lowest = own.levels;
          known_length = own.robust->frame_bits;
          x.reference_read = true;
        }
      }
      int hypotheses = 0;
      for (int j = deepest; j >= lowest; --j) {
        if (j < at.num_levels()) at.truncate(j);
        std::vector<int> lengths = robust_frame_lengths(at, ro, expected);
        if (known_length) lengths = {*known_length};
        if (lengths.empty()) continue;
        const InformedReading reading =
            fit_informed_reading(at, x.resampling.points, x.resampling.erased, ro);
        std::vector<RobustExtraction> per_length;
        for (int f : lengths) {
          progress.check();
          per_length.push_back(extract_robust_informed(at, reading, f, keys, ro));
        }
        RobustExtraction r = finish_framed_reading(std::move(per_length), lengths, expected);
        hypotheses += r.hypotheses;
        const bool first = !x.robust;
        if (first || r.intact) {
          x.robust = std::move(r);
          x.levels = j;
        }
        if (x.robust->intact) break;
      }
      if (!x.robust)
        throw ParameterError("the reference has no level with room for a robust frame (24 bits at the least)");
      x.robust->hypotheses = hypotheses;
    }
    // Read unframed, whether the reference carries the mark is learnt here (framed, it was read above).
    const bool unread = x.robust && x.robust->checked && !x.robust->intact;
    if (unread && !x.reference_read && robust_bits > 0) {
      progress.check();
      x.reference_read = extract_robust(reference_h, robust_bits, keys, params.robust, std::nullopt, progress).intact;
    }
    if (unread && !x.reference_read) {
      // The baseline as one more reading (issue 40: it read 1.00 after another editor's clustering where the
      // hat fit read -0.03): the resampled surface, erasures filled from the reference, on the reference's
      // connectivity, through the blind detector with its synchronisation and smoothing hypotheses. Only
      // when the reference carries no mark with this key (the original): the resampled points keep the
      // reference's positions along the surface, and on a watermarked reference those carry its mark, so the
      // unmarked original read against its watermarked copy verified (Informed.TheUnwatermarkedOriginal...).
      Hierarchy resampled = reference_h;
      resampled.reanalyze(x.resampling.points);
      progress.check();
      // Without the smoothing hypotheses: the resampled surface is the suspect's as it is, and undoing 1 to 50
      // smoothing iterations multiplied the reading's hypotheses by 51 (13,311 in all with a wrong key, a bound
      // of 1.2e-8 per extraction; issue 40 asks for 1e-9).
      WatermarkParams baseline = params;
      baseline.robust.unsmooth = 0;
      const Extraction b = extract_robust_at_any_level(resampled, keys, baseline, robust_bits, expected, progress);
      const int total = x.robust->hypotheses + (b.robust ? b.robust->hypotheses : 0);
      if (b.robust && b.robust->intact) {
        x.robust = *b.robust;
        x.levels = b.levels;
        x.reading = "resampled surface";
      }
      x.robust->hypotheses = total;
    }
  } catch (const ParameterError& e) {
    x.robust_error = e.what();
  } catch (const NotSemiregularError& e) {
    x.robust_error = e.what();
  }
  x.detection_ms = lap();
  return x;
}

}  // namespace hwm
