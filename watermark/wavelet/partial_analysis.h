// Partial analysis: the largest part of a mesh whose first 1-to-4 decomposition is intact, for a
// mesh that is no longer semiregular everywhere (cropped, faces deleted, a patch re-triangulated, a foreign
// part merged). A 1-to-4 group is a middle triangle whose three vertices are regular odd vertices and whose
// three edge-neighbours are corners at three distinct even vertices; groups are grown from extraordinary
// vertices across shared odd vertices, so a damaged region stops the growth instead of the whole analysis.
#pragma once

#include <cstdint>
#include <vector>

#include "wavelet/lazy_wavelet.h"

namespace hwm {

struct PartialAnalysis {
  // levels[0]: the whole input; levels[1], details[1]: the coarse mesh of the intact groups only (edges whose
  // other group is lost have one face). num_levels() is 0 when no group is intact.
  Hierarchy hierarchy;
  std::vector<std::uint8_t> covered;  // per input vertex: in an intact group
  int groups = 0;                     // intact 1-to-4 groups (coarse faces)
  int lost_faces = 0;                 // input faces in no intact group
};

// Groups reached from a seed count only in clusters of at least `min_cluster` groups (a few stray matches in
// an edited region are not structure), and only when the growth met an extraordinary vertex where it needed
// an odd one at most max(8, 2% of the groups) times (a seed that an edit made extraordinary labels its region
// shifted, and then meets every true even extraordinary vertex that way). Throws NotSemiregularError when the
// connectivity is not a manifold.
PartialAnalysis analyze_partial(const Mesh& mesh, int min_cluster = 8);

}  // namespace hwm
