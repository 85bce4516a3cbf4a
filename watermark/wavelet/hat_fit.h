// Fitting moves of the coarsest level's WCVs to normal offsets observed on the dense mesh (the informed
// extraction, docs/informed.md). Moving the WCV of coarsest edge e by t_e along a unit direction d_e moves
// every dense vertex v by hat_e(v) t_e d_e, hat_e being the lazy wavelet's synthesis of a unit coefficient
// (1 at the odd vertex, the midpoint rule below, at most three coarsest edges per dense vertex). Given, per
// dense vertex, the signed offset o_v along its vertex normal n_v from the reference to a suspect surface,
// the moves solve the least-squares problem  sum_v (n_v . sum_e hat_e(v) d_e t_e - o_v)^2  (a sparse normal
// system, LDLT, a tiny ridge). Only the normal offsets are used: what a resampled surface cannot say (where
// along the surface a vertex was) is never taken from the reference, so the reference's own mark cannot leak
// into the reading. An edge whose hat is observed on less than `min_observed` of its weight is erased.
//
// Nuisance terms: other tools' operators move the surface by a bias that follows the shape, not the
// mark. A voxel remesh, a vertex clustering or a decimation leaves the surface inside where it is convex and
// outside where it is concave by about h^2 kappa (h the operator's cell or edge), which at 0.5-1% of the
// diagonal is of the mark's size. Given per-vertex features f_k (the mean curvature, a constant), the fit
// solves  sum_v (n_v . sum_e hat_e(v) d_e t_e + sum_k b_k f_k(v) - o_v)^2  for the moves and the b_k together,
// so that the part of the offsets the features explain is not read as moves. The mark is keyed and
// pseudo-random over the edges, so it does not follow the curvature.
//
// `robust_passes` > 0: iteratively reweighted least squares, Huber weights at twice the residuals' robust
// spread (1.4826 times their median magnitude), so that a few wrong offsets (a ray through a thin part that hit
// the far side) do not pull the moves of their edges.
#pragma once

#include <cstdint>
#include <vector>

#include "wavelet/lazy_wavelet.h"

namespace hwm {

struct HatFit {
  std::vector<double> move;               // t_e per coarsest edge (0 where erased)
  std::vector<std::uint8_t> erased;       // per coarsest edge
  std::vector<Vec3> points;               // the reference's dense points moved by the fitted moves
  double residual_rms = 0;                // RMS of the offsets the moves do not explain (observed vertices)
  int observed = 0;                       // dense vertices with an offset
  std::vector<double> nuisance;           // b_k per nuisance feature
};

// `offset[v]` is read only where `observed[v]`; `direction` has one unit vector per coarsest edge.
// Throws ParameterError on size mismatches or when `h` has no level.
HatFit fit_coarsest_moves(const Hierarchy& h, const std::vector<Vec3>& direction, const std::vector<double>& offset,
                          const std::vector<std::uint8_t>& observed, double min_observed = 0.5,
                          const std::vector<std::vector<double>>& nuisance = {}, int robust_passes = 0);

// Mean curvature per vertex (half the cotangent Laplacian of the positions along the area-weighted normal,
// barycentric areas; positive where the surface is convex for outward normals), 0 where a vertex has no area.
std::vector<double> mean_curvature(const std::vector<Vec3>& points, const std::vector<Tri>& faces);

}  // namespace hwm
