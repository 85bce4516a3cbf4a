// Laplacian smoothing with uniform weights and simultaneous update, and its inverse on fixed connectivity: the
// smoothing attack of Section VII-B (attacks/attacks.h) and the robust extractor's smoothing hypotheses
// (schemes/robust_extract.cpp, docs/robust_sync.md) both use them.
#pragma once

#include <vector>

#include "core/mesh.h"
#include "core/progress.h"

namespace hwm {

// Laplacian smoothing (Taubin 1995 notation, uniform weights, simultaneous update):
// p <- p + lambda (mean of neighbours - p), `iterations` times.
void laplacian_smooth(Mesh& mesh, int iterations, double lambda = 0.10, Progress& progress = null_progress());

// The inverse of one laplacian_smooth iteration on fixed connectivity: given p, finds x with
// x + lambda (mean of x's neighbours - x) = p. The step is I - lambda L, L = I - D^-1 A with eigenvalues in
// [0, 2], so for lambda < 0.5 the sweep x <- p + lambda (x - mean of x's neighbours) contracts by 2 lambda at
// least; sweeps run until no coordinate moves by more than 1e-10 of the bounding-box diagonal (at most 60).
// Each vertex's update only reads the previous sweep, so the result does not depend on the thread count.
// Used by the robust extractor's smoothing hypotheses (docs/robust_sync.md).
class SmoothingInverse {
 public:
  // Throws ParameterError unless 0 < lambda < 0.5.
  SmoothingInverse(const std::vector<Tri>& faces, int vertices, double lambda = 0.10);
  void undo_step(std::vector<Vec3>& points) const;

 private:
  std::vector<int> offset_, neighbour_;
  double lambda_;
};

}  // namespace hwm
