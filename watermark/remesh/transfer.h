// The look of a textured input carried onto its remesh (hwm remesh on a glTF, a coloured PLY): every
// remeshed vertex lands on the input triangle closest to it, and the attributes the input's file stores per
// vertex (UVs, colours, normals, any other attribute) are interpolated there barycentrically. The input's
// file splits its vertices along its seams (UV seams, hard edges), where the values jump. A remeshed triangle
// is evaluated on its first corner's landing triangle: a corner that lands on a triangle whose values do not
// continue that one's (they differ from its affine extension by more than twice its own spread) takes the
// extended values instead, as a copy of the vertex; copies with the same values are shared, so a vertex on a
// seam is split once per side, as the input's seams split vertices. Integer attributes (JOINTS_n) take the
// nearest corner's value; NORMAL is renormalized. Deterministic: the closest-point search is exact and the
// faces are visited in order.
#pragma once

#include <string>
#include <vector>

#include "core/mesh.h"

namespace hwm {

// Attributes stored per vertex of a file (in the file's vertex order).
struct VertexAttribute {
  std::string name;     // "TEXCOORD_0", "COLOR_0", "NORMAL", "color" (a PLY's or OFF's RGB), ...
  int components = 0;
  bool integer = false;  // interpolating makes no sense (JOINTS_n): the nearest corner's value is taken
  std::vector<double> values;  // components per vertex
};

struct TransferredMesh {
  std::vector<Vec3> points;        // per output vertex (a remeshed vertex, or its copy in another chart)
  std::vector<Tri> faces;          // the remesh's faces over the output vertices
  std::vector<int> surface_of;     // output vertex -> remeshed vertex
  std::vector<VertexAttribute> attributes;  // per output vertex, the input's attributes in its order
  int seam_copies = 0;             // output vertices that are a second (third...) copy along a seam
};

// `file_points` and `file_faces`: the input as its file stores it (split vertices); `attributes`: per file
// vertex. The remesh's vertices are expected on (or near) the input's surface.
TransferredMesh transfer_attributes(const Mesh& remeshed, const std::vector<Vec3>& file_points,
                                    const std::vector<Tri>& file_faces, const std::vector<VertexAttribute>& attributes);

}  // namespace hwm
