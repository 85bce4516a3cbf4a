// 1-to-4 subdivision of a triangle mesh: midpoint (the lazy wavelet's own synthesis with zero WCVs) and
// Loop (Loop 1987, with the boundary crease rules). Both keep the input's vertices as the first V points,
// so the result is semiregular over the input. Used as connectivity attacks (Section IV-D) and to build
// large meshes for benchmarks.
#pragma once

#include "core/mesh.h"

namespace hwm {

enum class SubdivisionScheme { kMidpoint, kLoop };

Mesh subdivide(const Mesh& mesh, SubdivisionScheme scheme, int iterations = 1);

}  // namespace hwm
