// Connected components of a triangle mesh: vertices connected through its faces.
#pragma once

#include <vector>

#include "core/mesh.h"

namespace hwm {

// Each vertex's component, labelled by the smallest vertex index in it (a vertex of no face is its own).
std::vector<int> vertex_components(const Mesh& mesh);

}  // namespace hwm
