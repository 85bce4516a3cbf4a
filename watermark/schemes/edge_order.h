// Synchronisation and local geometry shared by the schemes: the descending-length ordering of a level's
// edges (Sections IV-B and V-A) with deterministic, geometric tie-breaking, and a canonical direction for
// WCVs whose norm is zero.
#pragma once

#include <vector>

#include "wavelet/lazy_wavelet.h"

namespace hwm {

// Edges of level j sorted by descending length. Exact ties are broken by the summed perimeter of the
// incident faces (descending), then by the lexicographic order of the endpoint coordinates, never by
// element indices.
std::vector<int> edges_by_length(const Hierarchy& h, int level);

// Unit vector for a WCV of edge e of level j when its own direction is undefined: the mean normal of the
// incident faces projected off the edge, or any unit vector perpendicular to the edge.
Vec3 canonical_direction(const Hierarchy& h, int level, int e);

}  // namespace hwm
