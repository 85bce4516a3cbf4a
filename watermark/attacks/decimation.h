// OpenMesh's decimater set up as the simplification attack and the remesher's base both use it: the quadric
// module as priority (no error bound) and two binary guards, no collapse turning a face normal by more than
// 60 degrees or creating a needle (aspect ratio above 10). Private to watermark/ (OpenMesh headers).
#pragma once

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>

#include "core/openmesh_bridge.h"

namespace hwm {

using OMeshDecimater = OpenMesh::Decimater::DecimaterT<OMesh>;

// Adds the quadric module and the two guards to `dec` (whose mesh has face normals).
void add_guarded_quadric(OMeshDecimater& dec);

}  // namespace hwm
