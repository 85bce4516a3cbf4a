// Informed extraction of the robust mark (docs/informed.md): the owner keeps the semiregular
// reference (the original or its watermarked copy: same connectivity, same decomposition, same coarsest
// level), so a suspect of any connectivity, pose and scale, possibly decimated, remeshed, subdivided, cropped
// or non-manifold, is aligned to it (informed/registration.h), its surface is resampled at the reference's
// vertices, and the robust detector reads the mark on the reference's connectivity with the embedding's own
// synchronisation, vertices without suspect surface being erasures. A symmetric shape's poses are read in turn;
// a surface of revolution's angle about its axis is searched by the mark (InformedOptions::turn_step_deg). A
// suspect that does not lie on the reference's surface after alignment is refused with a message and no
// payload.
#pragma once

#include <optional>
#include <string>

#include "informed/registration.h"
#include "schemes/hierarchical.h"

namespace hwm {

// The false-positive bound an informed extraction may spend: the poses of a symmetric shape are read
// in order until one more pose's hypotheses would take the bound past it (InformedExtraction::poses_skipped).
inline constexpr double kInformedFalsePositiveBudget = 1e-9;

struct InformedOptions {
  RegistrationOptions registration;
  // The suspect matches the reference when, after alignment, the RMS distance of its vertices to the reference
  // surface is at most `max_residual` of the diagonal and at least `min_overlap` of them lie on it.
  double max_residual = 0.01;
  double min_overlap = 0.5;
  // Resampling bound along the normals, fraction of the diagonal (registration.h: resample_at_reference).
  double bound = 0.01;
  // A continuous symmetry (registration.h: a surface of revolution), when no pose verified: the winner turned
  // about the fitted axis in steps of `turn_step_deg` is screened by the mark's soft score (one reading at the
  // deepest level with the first fit variant: the agreement of the soft values with their re-encoded codeword;
  // no check is evaluated, so a screen claims nothing), and the `turns_read` best turns are read in full, every
  // hypothesis of those counted in the bound.
  double turn_step_deg = 2;
  int turns_read = 6;
};

struct InformedExtraction {
  Registration registration;
  Resampling resampling;
  bool matched = false;
  std::string mismatch;  // why the suspect was refused (empty when matched)
  std::optional<RobustExtraction> robust;  // only when matched
  std::string robust_error;
  int levels = 0;  // the reference's J
  // Which reading gave `robust`: "blind" (the suspect's own connectivity, when it has a level, read first),
  // "hat fit" (the moves of the coarsest WCVs fitted to the suspect's normal offsets, the method of
  // docs/informed.md) or "resampled surface" (the resampled points on the reference's connectivity through the
  // blind detector, the plain baseline), tried when the hat fit does not verify; the hypotheses of all count in
  // the bound.
  std::string reading = "hat fit";
  // The reference read blind with this key (the watermarked copy): J and the frame's length came from it.
  bool reference_read = false;
  // Which of the registration's poses gave `robust` (0: its winner; k: alternatives[k - 1]) and how many were
  // read (a symmetric shape's images are read until one verifies).
  int pose = 0, poses_read = 0, poses_skipped = 0;
  // A continuous symmetry: the turns screened, and the turn about its axis (degrees from the registration's
  // pose) that gave `robust`, when one did (turn_found).
  int turns_screened = 0;
  double turn_deg = 0;
  bool turn_found = false;
  double registration_ms = 0, resampling_ms = 0, detection_ms = 0;
};

// `reference_h` is the reference analysed with the parameters' depth; `robust_bits` as for extract_watermarks
// (0: the robust frame, read at every J from the deepest down when max levels is automatic). Throws MeshError for a suspect without
// triangles; a mismatch is reported, not thrown.
InformedExtraction extract_informed(const Mesh& suspect, const Mesh& reference, const Hierarchy& reference_h,
                                    const Keys& keys, const WatermarkParams& params, int robust_bits,
                                    const std::optional<Bits>& expected = std::nullopt,
                                    const InformedOptions& options = {}, Progress& progress = null_progress());

// "the suspect does not match the reference: RMS residual 4.1% of the diagonal after alignment".
std::string mismatch_message(const Registration& r, const InformedOptions& o);

}  // namespace hwm
