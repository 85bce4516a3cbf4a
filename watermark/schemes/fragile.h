// Fragile watermark and authentication (Section VI, Algorithm 3, eqs. (4) to (9)): on every edge of level 1
// the acute angle theta between WCV and edge is quantised by M-symbol scalar Costa keeping its symbol
// (eqs. (4), (5)), the WCV is rotated in the plane of c and e, then the norm ratio r = |c| / |e| is
// quantised on the constrained codebook of the same symbol (eq. (6)). Dithers come from keyed lookup
// tables indexed by the local ratio gr_k (Fig. 5) with keyed scrambling of the value ranges; symbol
// mappings are keyed. Verification marks edges, then even vertices, then odd vertices (Section VI-B).
#pragma once

#include <memory>
#include <vector>

#include "keys/keys.h"
#include "schemes/marker.h"

namespace hwm {

struct FragileOptions {
  int symbols = 32;              // M
  double delta_theta = 60;       // Delta_theta in degrees
  double delta_r = 0.004;        // Delta_r
  double alpha_theta = 0.80;     // alpha_theta, eq. (5)
  double alpha_r = 0.99;         // alpha_r
  // When > 0: derive Delta_theta and Delta_r from this tolerated vertex distortion (in mesh units) by eqs. (8)
  // and (9) (eq. (9) read with the factor M, see docs/parameters.md).
  double tolerance = 0;
};

// The steps actually used (after eqs. (8), (9) when a tolerance is given).
struct FragileSteps {
  double delta_theta = 0, delta_r = 0;
};
FragileSteps fragile_steps(const Hierarchy& h, const FragileOptions& o);

std::unique_ptr<LevelMarker> make_fragile_marker(const Hierarchy& h, const Keys& keys, const FragileOptions& o);

struct FragileVerification {
  std::vector<std::uint8_t> edge_valid;    // per level-1 edge
  std::vector<std::uint8_t> vertex_valid;  // per vertex of the input, in file order
  int valid_edges = 0, invalid_edges = 0, valid_vertices = 0, invalid_vertices = 0;
  std::vector<int> invalid_vertex_ids;
  FragileSteps steps;
};
FragileVerification verify_fragile(const Hierarchy& h, const Keys& keys, const FragileOptions& o);

}  // namespace hwm
