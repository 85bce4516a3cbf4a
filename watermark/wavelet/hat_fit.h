// Fitting moves of the coarsest level's WCVs to normal offsets observed on the dense mesh (the informed
// extraction, docs/informed.md). Moving the WCV of coarsest edge e by t_e along a unit direction d_e moves
// every dense vertex v by hat_e(v) t_e d_e, hat_e being the lazy wavelet's synthesis of a unit coefficient
// (1 at the odd vertex, the midpoint rule below, at most three coarsest edges per dense vertex). Given, per
// dense vertex, the signed offset o_v along its vertex normal n_v from the reference to a suspect surface,
// the moves solve the least-squares problem  sum_v (n_v . sum_e hat_e(v) d_e t_e - o_v)^2  (a sparse normal
// system, LDLT, a tiny ridge). Only the normal offsets are used: what a resampled surface cannot say (where
// along the surface a vertex was) is never taken from the reference, so the reference's own mark cannot leak
// into the reading. An edge whose hat is observed on less than `min_observed` of its weight is erased.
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
};

// `offset[v]` is read only where `observed[v]`; `direction` has one unit vector per coarsest edge.
// Throws ParameterError on size mismatches or when `h` has no level.
HatFit fit_coarsest_moves(const Hierarchy& h, const std::vector<Vec3>& direction, const std::vector<double>& offset,
                          const std::vector<std::uint8_t>& observed, double min_observed = 0.5);

}  // namespace hwm
