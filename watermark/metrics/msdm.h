// MSDM, the mesh structural distortion measure (Lavoue, Drelie Gelasca, Dupont, Baskurt, Ebrahimi, SPIE 2006),
// for two meshes that share connectivity (the MSDM column of the paper's Tables III-VI). Per-vertex
// curvature from the normal-cycle tensor (Cohen-Steiner and Morvan 2003) on a ball of radius
// 0.005 x the largest bounding-box side (asin dihedral angles); per-vertex Gaussian-weighted curvature
// statistics on a window of radius 0.015 (sigma 0.008) of that side walked on each mesh as MEPP walks it (a
// stack, CGAL's circulation order, one sample per walked edge), the covariance pairing each sample with the
// nearest of the other mesh's within a band of indices; local MSDM = (0.4 L^3 + 0.4 C^3 + 0.2 S^3)^(1/3), the
// three terms with the stabiliser K in their denominators; global = the Minkowski mean with exponent 3. MSDM2
// as MEPP2's filter computes it. Both equal MEPP's and MEPP2's values on the reference pairs (docs/metrics.md).
#pragma once

#include <vector>

#include "core/mesh.h"
#include "core/progress.h"

namespace hwm {

struct MsdmOptions {
  double curvature_radius = 0.005;  // x the largest side of A's bounding box
  double window = 0.015;
  double sigma = 0.008;
  double weight_l = 0.4, weight_c = 0.4, weight_s = 0.2;
  // Local value (w_l L^a + w_c C^a + w_s S^a)^(1/a) with a = combination_exponent (3 in the 2006 paper);
  // global value the Minkowski mean of the local values with `exponent`.
  double combination_exponent = 3;
  double exponent = 3;
  // K added to the denominators of L, C and S (Lavoue 2011), over curvatures made dimensionless (times the
  // largest bounding-box side); 1 is MEPP's K. 0 gives the 2006 paper's bare ratios.
  double stabiliser = 1;
  bool float_coordinates = true;    // read coordinates as float first, as MEPP does
};

struct MsdmResult {
  double msdm = 0;
  std::vector<double> local;  // per vertex of A
};

// Per-vertex curvature (|kappa_1| + |kappa_2|) / 2 from the normal-cycle tensor on a ball of `radius`,
// divided by the ball's area pi radius^2 (in 1 / length: about 1 / R on a sphere of radius R).
std::vector<double> normal_cycle_curvature(const Mesh& mesh, double radius);

// Throws ParameterError when A and B do not share connectivity, Cancelled when `progress` is stopped (it is
// checked at every neighbourhood: the walks are quadratic where a few far outliers blow up the bounding
// box, as in MEPP).
MsdmResult msdm(const Mesh& a, const Mesh& b, const MsdmOptions& o = {}, const Progress& progress = null_progress());

// MSDM2 (Lavoue 2011) as MEPP2 computes it: multiscale, and no shared connectivity needed. Per direction, the
// windows lie on one mesh and the other's curvature is matched to each of its vertices through the closest
// face (Heron-area weights of the unprojected vertex); scale s uses curvature radius (curvature_radius +
// s radius_step) x the largest side of the windowed mesh's bounding box and a window window_factor times
// larger. See docs/metrics.md.
struct Msdm2Options {
  int scales = 3;
  double curvature_radius = 0.002;
  double radius_step = 0.001;
  double window_factor = 5;   // window radius / curvature radius
  double sigma_factor = 0.5;  // Gaussian sigma / window radius
  // The local value per scale is linear in L, C and S (Lavoue 2011: (L + C + 0.5 S) / 2.5, i.e. the
  // weights 0.4 / 0.4 / 0.2 with exponent 1); it replaces msdm.combination_exponent. MEPP2's values need it
  // (docs/metrics.md): the 2006 cube combination is 1.04 to 1.47 times them.
  double combination_exponent = 1;
  MsdmOptions msdm;           // weights, pooling exponent, stabiliser (its float_coordinates is MSDM's alone)
  bool float_coordinates = false;  // MEPP2 reads coordinates as double
};

struct Msdm2Result {
  double msdm2 = 0;  // mean of the two directions
  double original_to_degraded = 0;  // windows on the degraded mesh, the original's curvature matched to it
  double degraded_to_original = 0;  // windows on the original
  std::vector<double> local_degraded, local_original;
};

// Throws Cancelled when `progress` is stopped (checked as in msdm).
Msdm2Result msdm2(const Mesh& original, const Mesh& degraded, const Msdm2Options& o = {},
                  const Progress& progress = null_progress());

}  // namespace hwm
