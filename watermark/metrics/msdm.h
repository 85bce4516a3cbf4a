// MSDM, the mesh structural distortion measure (Lavoue, Drelie Gelasca, Dupont, Baskurt, Ebrahimi, SPIE 2006),
// for two meshes that share connectivity (the MSDM column of the paper's Tables III-VI). Per-vertex
// curvature from the normal-cycle tensor (Cohen-Steiner and Morvan 2003) on a ball of radius
// 0.005 x the largest bounding-box side; per-vertex Gaussian-weighted curvature statistics on a window of
// radius 0.015 (sigma 0.008) of that side; local MSDM = (0.4 L^3 + 0.4 C^3 + 0.2 S^3)^(1/3); global = the
// Minkowski mean with exponent 3. Definitions and measured agreement with MEPP in docs/metrics.md.
#pragma once

#include <vector>

#include "core/mesh.h"

namespace hwm {

struct MsdmOptions {
  double curvature_radius = 0.005;  // x the largest side of A's bounding box
  double window = 0.015;
  double sigma = 0.008;
  double weight_l = 0.4, weight_c = 0.4, weight_s = 0.2;
  double exponent = 3;
  bool float_coordinates = true;    // read coordinates as float first, as MEPP does
};

struct MsdmResult {
  double msdm = 0;
  std::vector<double> local;  // per vertex of A
};

// Per-vertex curvature (|kappa_1| + |kappa_2|) / 2 from the normal-cycle tensor on a ball of `radius`.
std::vector<double> normal_cycle_curvature(const Mesh& mesh, double radius);

// Throws ParameterError when A and B do not share connectivity.
MsdmResult msdm(const Mesh& a, const Mesh& b, const MsdmOptions& o = {});

}  // namespace hwm
