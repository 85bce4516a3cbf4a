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
  // The poses to read: the registration's winner, then its alternatives (a symmetric shape's images), until
  // one verifies; every pose's hypotheses count in the bound.
  std::vector<Pose> poses{{x.registration.transform, x.registration.rms_residual, x.registration.overlap}};
  poses.insert(poses.end(), x.registration.alternatives.begin(), x.registration.alternatives.end());
  auto resample = [&](const Pose& pose) {
    Mesh aligned = suspect;
    for (Vec3& p : aligned.points) p = pose.transform.apply(p);
    return resample_at_reference(aligned, reference, options.bound * x.registration.diagonal);
  };
  x.resampling = resample(poses[0]);
  x.resampling_ms = lap();
  progress.check();
  try {
    // Framed: with max levels automatic, the reference read at J, J - 1, ... until the payload
    // verifies; the fit depends on no length, so each J's reading serves every frame length.
    // When the reference is the watermarked copy it tells J and the frame's length: read blind, its own mark
    // verifies at the first hypothesis, and the suspect is then read at that J and length only, which keeps
    // the suspect's bound at one reading's (docs/informed.md). Otherwise every J and length is tried.
    // No smoothing hypotheses on the fitted reading: the fitted points are the reference's own detail plus the
    // fitted moves, so undoing smoothing on them amplifies that detail rather than the suspect's (measured on
    // the bundled bunny at J = 4: 3 iterations of smoothing read intact without them, 10 and 30 read chance
    // with and without them), and they multiplied every reading's hypotheses by 51 (the 1e-9 budget).
    RobustOptions unframed = params.robust;
    unframed.unsmooth = 0;
    RobustOptions ro = unframed;
    ro.framed = true;
    Hierarchy at = reference_h;
    int deepest = reference_h.num_levels();
    int lowest = params.max_levels >= 0 ? deepest : 1;
    std::optional<int> known_length;
    if (robust_bits == 0) {
      const Extraction own = extract_robust_at_any_level(reference_h, keys, params, 0, expected, progress);
      if (own.robust && own.robust->intact && own.robust->frame_bits > 0) {
        if (own.levels < deepest) at.truncate(own.levels);
        deepest = lowest = own.levels;
        known_length = own.robust->frame_bits;
        x.reference_read = true;
      }
    }
    std::optional<bool> reference_marked;  // unframed: whether the reference carries the mark, learnt once
    struct PoseReading {
      std::optional<RobustExtraction> robust;
      int levels = 0, hypotheses = 0;
      std::string reading = "hat fit";
    };
    auto read = [&](const Resampling& rs) {
      PoseReading out;
      out.levels = reference_h.num_levels();
      // Each reading in every fit variant until one verifies: the robust fit with curvature terms
      // that absorb an operator's shape-following bias (a voxel remesh, a clustering: hat_fit.h), the plain
      // fit, three curvature scales; all count in the bound.
      const std::vector<FitVariant>& variants = informed_fit_variants();
      if (robust_bits > 0) {
        for (const FitVariant& variant : variants) {
          const InformedReading reading = fit_informed_reading(reference_h, rs.points, rs.erased, unframed, variant);
          RobustExtraction r = extract_robust_informed(reference_h, reading, robust_bits, keys, unframed, expected);
          out.hypotheses += r.hypotheses;
          if (!out.robust || r.intact) out.robust = std::move(r);
          if (out.robust->intact) break;
        }
      } else {
        Hierarchy level = at;
        for (int j = deepest; j >= lowest; --j) {
          if (j < level.num_levels()) level.truncate(j);
          std::vector<int> lengths = robust_frame_lengths(level, ro, expected);
          if (known_length) lengths = {*known_length};
          if (lengths.empty()) continue;
          for (const FitVariant& variant : variants) {
            const InformedReading reading = fit_informed_reading(level, rs.points, rs.erased, ro, variant);
            std::vector<RobustExtraction> per_length;
            for (int f : lengths) {
              progress.check();
              per_length.push_back(extract_robust_informed(level, reading, f, keys, ro));
            }
            RobustExtraction r = finish_framed_reading(std::move(per_length), lengths, expected);
            out.hypotheses += r.hypotheses;
            if (!out.robust || r.intact) {
              out.robust = std::move(r);
              out.levels = j;
            }
            if (out.robust->intact) break;
          }
          if (out.robust->intact) break;
        }
        if (!out.robust)
          throw ParameterError("the reference has no level with room for a robust frame (24 bits at the least)");
      }
      const bool unread = out.robust->checked && !out.robust->intact;
      if (unread && !x.reference_read && robust_bits > 0 && !reference_marked) {
        progress.check();
        reference_marked = extract_robust(reference_h, robust_bits, keys, params.robust, std::nullopt, progress).intact;
      }
      if (unread && !x.reference_read && !reference_marked.value_or(false)) {
        // The baseline as one more reading (it read 1.00 after another editor's clustering where the
        // hat fit read -0.03): the resampled surface, erasures filled from the reference, on the reference's
        // connectivity, through the blind detector with its synchronisation hypotheses. Only when the
        // reference carries no mark with this key (the original): the resampled points keep the reference's
        // positions along the surface, and on a watermarked reference those carry its mark, so the unmarked
        // original read against its watermarked copy verified (Informed.TheUnwatermarkedOriginal...).
        Hierarchy resampled = reference_h;
        resampled.reanalyze(rs.points);
        progress.check();
        // Without the smoothing hypotheses: the resampled surface is the suspect's as it is, and undoing 1 to 50
        // smoothing iterations multiplied the reading's hypotheses by 51 (13,311 in all with a wrong key, a
        // bound of 1.2e-8 per extraction; the budget is 1e-9).
        WatermarkParams baseline = params;
        baseline.robust.unsmooth = 0;
        const Extraction b = extract_robust_at_any_level(resampled, keys, baseline, robust_bits, expected, progress);
        out.hypotheses += b.robust ? b.robust->hypotheses : 0;
        if (b.robust && b.robust->intact) {
          out.robust = *b.robust;
          out.levels = b.levels;
          out.reading = "resampled surface";
        }
      }
      return out;
    };
    int hypotheses = 0;
    for (size_t k = 0; k < poses.size(); ++k) {
      // The poses are read in order while the bound allows one more pose's hypotheses (as many as the first's).
      if (k > 0 && robust_false_positive_bound(hypotheses + hypotheses / static_cast<int>(k)) > kInformedFalsePositiveBudget) {
        x.poses_skipped = static_cast<int>(poses.size() - k);
        break;
      }
      Resampling rs;
      if (k > 0) {
        Clock::time_point t0 = Clock::now();
        rs = resample(poses[k]);
        x.resampling_ms += ms_since(t0);
      }
      PoseReading r = read(k == 0 ? x.resampling : rs);
      hypotheses += r.hypotheses;
      x.poses_read = static_cast<int>(k) + 1;
      const bool take = k == 0 || r.robust->intact;
      if (take) {
        x.robust = std::move(r.robust);
        x.levels = r.levels;
        x.reading = r.reading;
        x.pose = static_cast<int>(k);
        if (k > 0) {
          x.resampling = std::move(rs);
          x.registration.transform = poses[k].transform;
          x.registration.rms_residual = poses[k].rms_residual;
          x.registration.overlap = poses[k].overlap;
        }
      }
      if (x.robust->intact) break;
    }
    x.robust->hypotheses = hypotheses;
  } catch (const ParameterError& e) {
    x.robust_error = e.what();
  } catch (const NotSemiregularError& e) {
    x.robust_error = e.what();
  }
  x.detection_ms = lap();
  return x;
}

}  // namespace hwm
