// The double-precision OpenMesh triangle mesh used where OpenMesh does the work (the decimater, the
// remesher's maps), and the conversions to and from hwm::Mesh. Private to watermark/: only .cpp files include it,
// and attacks/decimation.h, a private header itself that only the decimating .cpp files include, so OpenMesh's
// headers stay out of every other translation unit.
#pragma once

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <string>

#include "core/mesh.h"

namespace hwm {

struct OpenMeshTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<OpenMeshTraits>;

// Vertices and faces in OpenMesh's order; returns false (and `bad_face` its size) on a face that is not a triangle.
bool from_openmesh(const OMesh& om, Mesh& out, int* bad_face = nullptr);
// Throws MeshError when OpenMesh refuses a face (non-manifold input). Silences OpenMesh's own output streams
// first (quiet_openmesh), so nothing of OpenMesh reaches the terminal.
OMesh to_openmesh(const Mesh& m);
void quiet_openmesh();

}  // namespace hwm
