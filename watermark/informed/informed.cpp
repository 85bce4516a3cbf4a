#include "informed/informed.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/digits.h"
#include "core/stopwatch.h"

#include "core/error.h"

namespace hwm {

namespace {
std::string percent(double x) { return percent_text(x, 2); }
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

namespace {

// One informed extraction (informed.h): the registration, the resampling at the reference's vertices, the
// suspect read blind on its own connectivity when it has one, then each pose read (the winner, then a symmetric
// shape's images) in every fit variant, and the plain resampled surface as one more reading, until one verifies
// or the false-positive budget is spent.
class InformedReader {
 public:
  InformedReader(const Mesh& suspect, const Mesh& reference, const Hierarchy& reference_h, const Keys& keys,
                 const WatermarkParams& params, int robust_bits, const std::optional<Bits>& expected,
                 const InformedOptions& options, Progress& progress)
      : suspect_(suspect), reference_(reference), reference_h_(reference_h), keys_(keys), params_(params),
        robust_bits_(robust_bits), expected_(expected), options_(options), progress_(progress) {
    x_.levels = reference_h.num_levels();
  }

  // The registration and the winner's resampling; false when the suspect does not match the reference.
  bool register_suspect() {
    x_.registration = register_to_reference(suspect_, reference_, options_.registration, progress_);
    x_.registration_ms = lap();
    x_.mismatch = mismatch_message(x_.registration, options_);
    if (!x_.mismatch.empty()) return false;
    x_.matched = true;
    poses_ = {{x_.registration.transform, x_.registration.rms_residual, x_.registration.overlap}};
    poses_.insert(poses_.end(), x_.registration.alternatives.begin(), x_.registration.alternatives.end());
    x_.resampling = resample(poses_[0]);
    x_.resampling_ms = lap();
    progress_.check();
    return true;
  }

  // Framed: with max levels automatic, the reference read at J, J - 1, ... until the payload verifies; the fit
  // depends on no length, so each J's reading serves every frame length. When the reference is the watermarked
  // copy it tells J and the frame's length: read blind, its own mark verifies at the first hypothesis, and the
  // suspect is then read at that J and length only, which keeps the suspect's bound at one reading's
  // (docs/informed.md). Otherwise every J and length is tried.
  // No smoothing hypotheses on the fitted reading: the fitted points are the reference's own detail plus the
  // fitted moves, so undoing smoothing on them amplifies that detail rather than the suspect's (measured on the
  // bundled bunny at J = 4: 3 iterations of smoothing read intact without them, 10 and 30 read chance with and
  // without them), and they multiplied every reading's hypotheses by 51 (the 1e-9 budget).
  void learn_from_reference() {
    unframed_ = params_.robust;
    unframed_.unsmooth = 0;
    framed_ = unframed_;
    framed_.framed = true;
    at_ = reference_h_;
    deepest_ = reference_h_.num_levels();
    lowest_ = params_.max_levels >= 0 ? deepest_ : 1;
    if (robust_bits_ != 0) return;
    const Extraction own = extract_robust_at_any_level(reference_h_, keys_, params_, 0, expected_, progress_);
    if (own.robust && own.robust->intact && own.robust->frame_bits > 0) {
      if (own.levels < deepest_) at_.truncate(own.levels);
      deepest_ = lowest_ = own.levels;
      known_length_ = own.robust->frame_bits;
      x_.reference_read = true;
    }
  }

  // The suspect read blind on its own connectivity, when it has a level: a suspect that kept the connectivity
  // (stored, quantised, moved, or an untouched copy of a shape whose symmetry leaves the pose to the mark) reads
  // there whatever the registration says, so the route never reads below plain `hwm extract`. Without the
  // smoothing hypotheses, and at the J and frame length the reference told when it told them, so that its
  // hypotheses (counted in the bound) stay few. True when it verified.
  bool read_blind() {
    std::vector<int> opposites;
    try {
      validate_mesh(suspect_, "suspect", &opposites);
    } catch (const Error&) {
      return false;  // a soup or a non-manifold suspect has no levels of its own
    }
    Hierarchy h = analyze(suspect_, AnalysisOptions{}, null_progress(), std::move(opposites));
    if (h.num_levels() < 1) return false;
    WatermarkParams p = params_;
    p.robust.unsmooth = 0;
    if (x_.reference_read) {
      if (h.num_levels() < deepest_) return false;
      h.truncate(deepest_);
      p.max_levels = deepest_;
    }
    progress_.check();
    const Extraction b = extract_robust_at_any_level(h, keys_, p, robust_bits_, expected_, progress_);
    if (!b.robust) return false;
    blind_hypotheses_ = b.robust->hypotheses;
    if (!b.robust->intact) return false;
    x_.robust = *b.robust;
    x_.levels = b.levels;
    x_.reading = "blind";
    x_.poses_read = 0;
    return true;
  }

  // The poses in order while the bound allows one more pose's hypotheses (as many as the first's); every
  // pose's hypotheses count in the bound, the blind reading's too.
  void read_poses() {
    int hypotheses = blind_hypotheses_;
    for (size_t k = 0; k < poses_.size(); ++k) {
      if (k > 0 && robust_false_positive_bound(hypotheses + (hypotheses - blind_hypotheses_) / static_cast<int>(k)) >
                       kInformedFalsePositiveBudget) {
        x_.poses_skipped = static_cast<int>(poses_.size() - k);
        break;
      }
      Resampling rs;
      if (k > 0) {
        Clock::time_point t0 = Clock::now();
        rs = resample(poses_[k]);
        x_.resampling_ms += ms_since(t0);
      }
      PoseReading r = read_pose(k == 0 ? x_.resampling : rs);
      hypotheses += r.hypotheses;
      x_.poses_read = static_cast<int>(k) + 1;
      if (k == 0 || r.robust->intact) take(k, std::move(r), std::move(rs));
      if (x_.robust->intact) break;
    }
    x_.robust->hypotheses = hypotheses;
  }

  // A surface of revolution (a continuous symmetry found on the reference): the geometry cannot tell the angle
  // about its axis, so the winner's turns are screened by the mark (screen_scores: per frame length, at the
  // deepest level) on a grid of twice InformedOptions::turn_step_deg, the best `turns_read` refined one step
  // either way, and the best (turn, length) pairs read in full at that length, each at least two steps from a
  // turn already read at it, while the bound allows one more reading. Against a watermarked reference each
  // turn read is refined first (its mark lets the fine stage lock on).
  void read_turns() {
    if (!x_.robust || x_.robust->intact || x_.poses_read == 0) return;
    const Symmetry* axis = nullptr;
    for (const Symmetry& s : x_.registration.symmetries)
      if (s.continuous) axis = &s;
    const double step = options_.turn_step_deg;
    if (!axis || !(step > 0) || options_.turns_read < 1) return;
    const int n = std::max(2, static_cast<int>(std::lround(180.0 / step)));
    const double coarse = 360.0 / n;
    struct Turn {
      double score, deg;
      int length;
    };
    std::vector<Turn> scored;
    Mesh aligned = suspect_;
    for (Vec3& p : aligned.points) p = poses_[0].transform.apply(p);
    auto screen = [&](const std::vector<double>& degrees) {
      Clock::time_point t0 = Clock::now();
      double detection = 0;
      resample_turned(aligned, reference_, options_.bound * x_.registration.diagonal, axis->center, axis->axis, degrees,
                      [&](size_t k, const Resampling& rs) {
                        progress_.check();
                        Clock::time_point t1 = Clock::now();
                        for (const auto& [score, length] : screen_scores(rs)) scored.push_back({score, degrees[k], length});
                        detection += ms_since(t1);
                        ++x_.turns_screened;
                      });
      x_.resampling_ms += ms_since(t0) - detection;
    };
    auto by_score = [](const Turn& a, const Turn& b) { return a.score > b.score; };
    std::vector<double> grid;
    for (int k = 1; k < n; ++k) grid.push_back(coarse * k);
    screen(grid);
    std::stable_sort(scored.begin(), scored.end(), by_score);
    std::vector<double> peaks, around;
    for (const Turn& t : scored) {
      if (static_cast<int>(peaks.size()) == options_.turns_read) break;
      if (std::find(peaks.begin(), peaks.end(), t.deg) != peaks.end()) continue;
      peaks.push_back(t.deg);
      around.insert(around.end(), {t.deg - coarse / 2, t.deg + coarse / 2});
    }
    screen(around);
    std::stable_sort(scored.begin(), scored.end(), by_score);
    int hypotheses = x_.robust->hypotheses;
    std::vector<Turn> read;
    int per_reading = 1;
    for (const Turn& t : scored) {
      if (static_cast<int>(read.size()) == options_.turns_read) break;
      bool near = false;
      for (const Turn& r : read) near = near || (r.length == t.length && std::abs(std::remainder(t.deg - r.deg, 360.0)) < 1.5 * coarse);
      if (near) continue;
      if (robust_false_positive_bound(hypotheses + per_reading) > kInformedFalsePositiveBudget) break;
      read.push_back(t);
      poses_.push_back(turned(poses_[0], *axis, t.deg));
      if (x_.reference_read || reference_marked_.value_or(false)) {
        RegistrationOptions fine = options_.registration;
        fine.start = poses_.back().transform;
        Clock::time_point t0 = Clock::now();
        const Registration r = register_to_reference(suspect_, reference_, fine, progress_);
        x_.registration_ms += ms_since(t0);
        if (r.rms_residual < poses_.back().rms_residual) poses_.back() = {r.transform, r.rms_residual, r.overlap};
      }
      Clock::time_point t0 = Clock::now();
      Resampling rs = resample(poses_.back());
      x_.resampling_ms += ms_since(t0);
      PoseReading r = robust_bits_ > 0 ? read_pose(rs) : read_at_length(rs, t.length);
      hypotheses += r.hypotheses;
      per_reading = std::max(per_reading, r.hypotheses);
      ++x_.poses_read;
      if (r.robust->intact) {
        take(poses_.size() - 1, std::move(r), std::move(rs));
        x_.turn_deg = t.deg;
        x_.turn_found = true;
        break;
      }
    }
    x_.robust->hypotheses = hypotheses;
  }

  void set_error(const std::string& e) { x_.robust_error = e; }

  InformedExtraction finish() {
    x_.detection_ms = lap();
    return std::move(x_);
  }
  // A suspect that did not match: the registration's figures only (no detection time).
  InformedExtraction finish_unmatched() { return std::move(x_); }

 private:
  struct PoseReading {
    std::optional<RobustExtraction> robust;
    int levels = 0, hypotheses = 0;
    std::string reading = "hat fit";
  };

  double lap() {
    const double ms = ms_since(t_);
    t_ = Clock::now();
    return ms;
  }

  // `pose` followed by a turn of `deg` degrees about the axis of `axis` (in the reference's frame).
  // The rotation's columns and the translation turned.
  static Pose turned(const Pose& pose, const Symmetry& axis, double deg) {
    const double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
    const Vec3 u = normalized(axis.axis);
    Pose out = pose;
    std::array<double, 9>& q = out.transform.rotation;
    for (int j = 0; j < 3; ++j) {
      const Vec3 col = rotate_about(Vec3{q[j], q[3 + j], q[6 + j]}, u, c, s);
      q[j] = col.x, q[3 + j] = col.y, q[6 + j] = col.z;
    }
    out.transform.translation = rotate_about(pose.transform.translation - axis.center, u, c, s) + axis.center;
    return out;
  }

  // The screen of one turn, per frame length (the one the reference told, or each; robust_bits when read
  // unframed): the first fit variant at the deepest level, and screen_of its reading. No check.
  std::vector<std::pair<double, int>> screen_scores(const Resampling& rs) const {
    const FitVariant& variant = informed_fit_variants().front();
    if (robust_bits_ > 0) {
      const InformedReading reading = fit_informed_reading(reference_h_, rs.points, rs.erased, unframed_, variant);
      return {{screen_of(extract_robust_informed(reference_h_, reading, robust_bits_, keys_, unframed_, std::nullopt)), robust_bits_}};
    }
    std::vector<int> lengths = robust_frame_lengths(at_, framed_, expected_);
    if (known_length_) lengths = {*known_length_};
    const InformedReading reading = fit_informed_reading(at_, rs.points, rs.erased, framed_, variant);
    std::vector<std::pair<double, int>> out;
    for (int f : lengths) out.emplace_back(screen_of(extract_robust_informed(at_, reading, f, keys_, framed_)), f);
    return out;
  }

  // A framed reading at the deepest level and one frame length, in every fit variant until one verifies.
  PoseReading read_at_length(const Resampling& rs, int length) const {
    PoseReading out;
    out.levels = at_.num_levels();
    for (const FitVariant& variant : informed_fit_variants()) {
      progress_.check();
      const InformedReading reading = fit_informed_reading(at_, rs.points, rs.erased, framed_, variant);
      RobustExtraction r = finish_framed_reading({extract_robust_informed(at_, reading, length, keys_, framed_)}, {length}, expected_);
      out.hypotheses += r.hypotheses;
      if (!out.robust || r.intact) out.robust = std::move(r);
      if (out.robust->intact) break;
    }
    return out;
  }

  // How far the copies' agreement lies above chance, in standard deviations of the agreement of as many pairs
  // of random symbols (so that frame lengths with few pairs, whose agreement is noisy, do not win the maximum;
  // the Viterbi decoder's agreement with its own re-encoding is about 0.9 at every turn of a half-cropped
  // vase); with one copy, the soft agreement.
  static double screen_of(const RobustExtraction& r) {
    if (r.copy_pairs == 0) return r.score;
    return (r.copy_agreement - 0.5) * 2 * std::sqrt(static_cast<double>(r.copy_pairs));
  }

  Resampling resample(const Pose& pose) const {
    Mesh aligned = suspect_;
    for (Vec3& p : aligned.points) p = pose.transform.apply(p);
    return resample_at_reference(aligned, reference_, options_.bound * x_.registration.diagonal);
  }

  void take(size_t k, PoseReading r, Resampling rs) {
    x_.robust = std::move(r.robust);
    x_.levels = r.levels;
    x_.reading = r.reading;
    x_.pose = static_cast<int>(k);
    if (k > 0) {
      x_.resampling = std::move(rs);
      x_.registration.transform = poses_[k].transform;
      x_.registration.rms_residual = poses_[k].rms_residual;
      x_.registration.overlap = poses_[k].overlap;
    }
  }

  // Each reading in every fit variant until one verifies: the robust fit with curvature terms that absorb an
  // operator's shape-following bias (a voxel remesh, a clustering: hat_fit.h), the plain fit, three curvature
  // scales; all count in the bound. Then, when nothing verified, the baseline.
  PoseReading read_pose(const Resampling& rs) {
    PoseReading out;
    out.levels = reference_h_.num_levels();
    if (robust_bits_ > 0) read_fitted_unframed(rs, out);
    else read_fitted_framed(rs, out);
    const bool unread = out.robust->checked && !out.robust->intact;
    if (unread && !x_.reference_read && robust_bits_ > 0 && !reference_marked_) {
      progress_.check();
      reference_marked_ = extract_robust(reference_h_, robust_bits_, keys_, params_.robust, std::nullopt, progress_).intact;
    }
    if (unread && !x_.reference_read && !reference_marked_.value_or(false)) read_baseline(rs, out);
    return out;
  }

  void read_fitted_unframed(const Resampling& rs, PoseReading& out) const {
    for (const FitVariant& variant : informed_fit_variants()) {
      const InformedReading reading = fit_informed_reading(reference_h_, rs.points, rs.erased, unframed_, variant);
      RobustExtraction r = extract_robust_informed(reference_h_, reading, robust_bits_, keys_, unframed_, expected_);
      out.hypotheses += r.hypotheses;
      if (!out.robust || r.intact) out.robust = std::move(r);
      if (out.robust->intact) break;
    }
  }

  void read_fitted_framed(const Resampling& rs, PoseReading& out) const {
    Hierarchy level = at_;
    for (int j = deepest_; j >= lowest_; --j) {
      if (j < level.num_levels()) level.truncate(j);
      std::vector<int> lengths = robust_frame_lengths(level, framed_, expected_);
      if (known_length_) lengths = {*known_length_};
      if (lengths.empty()) continue;
      for (const FitVariant& variant : informed_fit_variants()) {
        const InformedReading reading = fit_informed_reading(level, rs.points, rs.erased, framed_, variant);
        std::vector<RobustExtraction> per_length;
        for (int f : lengths) {
          progress_.check();
          per_length.push_back(extract_robust_informed(level, reading, f, keys_, framed_));
        }
        RobustExtraction r = finish_framed_reading(std::move(per_length), lengths, expected_);
        out.hypotheses += r.hypotheses;
        if (!out.robust || r.intact) {
          out.robust = std::move(r);
          out.levels = j;
        }
        if (out.robust->intact) break;
      }
      if (out.robust->intact) break;
    }
    if (!out.robust) throw ParameterError("the reference has no level with room for a robust frame (24 bits at the least)");
  }

  // The baseline as one more reading (it read 1.00 after another editor's clustering where the hat fit read
  // -0.03): the resampled surface, erasures filled from the reference, on the reference's connectivity, through
  // the blind detector with its synchronisation hypotheses. Only when the reference carries no mark with this
  // key (the original): the resampled points keep the reference's positions along the surface, and on a
  // watermarked reference those carry its mark, so the unmarked original read against its watermarked copy
  // verified (Informed.TheUnwatermarkedOriginal...). Without the smoothing hypotheses: the resampled surface is
  // the suspect's as it is, and undoing 1 to 50 smoothing iterations multiplied the reading's hypotheses by 51
  // (13,311 in all with a wrong key, a bound of 1.2e-8 per extraction; the budget is 1e-9).
  void read_baseline(const Resampling& rs, PoseReading& out) const {
    Hierarchy resampled = reference_h_;
    resampled.reanalyze(rs.points);
    progress_.check();
    WatermarkParams baseline = params_;
    baseline.robust.unsmooth = 0;
    const Extraction b = extract_robust_at_any_level(resampled, keys_, baseline, robust_bits_, expected_, progress_);
    out.hypotheses += b.robust ? b.robust->hypotheses : 0;
    if (b.robust && b.robust->intact) {
      out.robust = *b.robust;
      out.levels = b.levels;
      out.reading = "resampled surface";
    }
  }

  const Mesh& suspect_;
  const Mesh& reference_;
  const Hierarchy& reference_h_;
  const Keys& keys_;
  const WatermarkParams& params_;
  const int robust_bits_;
  const std::optional<Bits>& expected_;
  const InformedOptions& options_;
  Progress& progress_;
  InformedExtraction x_;
  Clock::time_point t_ = Clock::now();
  std::vector<Pose> poses_;
  RobustOptions unframed_, framed_;
  Hierarchy at_;  // the reference at the J its own mark tells, when it tells one
  int deepest_ = 0, lowest_ = 1;
  std::optional<int> known_length_;
  std::optional<bool> reference_marked_;  // unframed: whether the reference carries the mark, learnt once
  int blind_hypotheses_ = 0;              // the blind reading's, on the suspect's own connectivity
};

}  // namespace

InformedExtraction extract_informed(const Mesh& suspect, const Mesh& reference, const Hierarchy& reference_h,
                                    const Keys& keys, const WatermarkParams& params, int robust_bits,
                                    const std::optional<Bits>& expected, const InformedOptions& options,
                                    Progress& progress) {
  if (reference_h.levels.empty() || reference_h.levels[0].points.size() != reference.points.size())
    throw ParameterError("the reference hierarchy does not belong to the reference mesh");
  InformedReader reader(suspect, reference, reference_h, keys, params, robust_bits, expected, options, progress);
  if (!reader.register_suspect()) return reader.finish_unmatched();
  try {
    reader.learn_from_reference();
    if (!reader.read_blind()) {
      reader.read_poses();
      reader.read_turns();
    }
  } catch (const ParameterError& e) {
    reader.set_error(e.what());
  } catch (const NotSemiregularError& e) {
    reader.set_error(e.what());
  }
  return reader.finish();
}

}  // namespace hwm
