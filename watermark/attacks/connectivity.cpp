// Connectivity attacks (Section IV-D): cropping and quadric-error simplification through OpenMesh's
// decimater. The marks are not expected to survive them; extraction must say the structure is gone.
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>

#include "attacks/attacks.h"
#include "attacks/decimation.h"
#include "core/error.h"
#include "core/openmesh_bridge.h"

namespace hwm {

namespace {

// Keeps the faces in `keep`, drops the vertices no kept face uses, and composes `source`.
void keep_faces(Mesh& mesh, const std::vector<std::uint8_t>& keep, std::vector<int>* source) {
  std::vector<int> index(mesh.points.size(), -1);
  Mesh out;
  std::vector<int> src;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!keep[f]) continue;
    Tri t = mesh.faces[f];
    for (int& v : t) {
      if (index[v] < 0) {
        index[v] = out.num_vertices();
        out.points.push_back(mesh.points[v]);
        if (!mesh.colors.empty()) out.colors.push_back(mesh.colors[v]);
        src.push_back(source && !source->empty() ? (*source)[v] : v);
      }
      v = index[v];
    }
    out.faces.push_back(t);
  }
  if (out.faces.empty()) throw ParameterError("the crop removed every face");
  mesh = std::move(out);
  if (source) *source = std::move(src);
}

}  // namespace

void crop(Mesh& mesh, double fraction, std::vector<int>* source) {
  const BoundingBox bb = bounding_box(mesh.points);
  const Vec3 ext = bb.max - bb.min;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  const double cut = bb.max[axis] - fraction * ext[axis];
  std::vector<std::uint8_t> keep(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Tri& t = mesh.faces[f];
    keep[f] = (mesh.points[t[0]][axis] + mesh.points[t[1]][axis] + mesh.points[t[2]][axis]) / 3 <= cut;
  }
  keep_faces(mesh, keep, source);
}

void add_guarded_quadric(OMeshDecimater& dec) {
  OpenMesh::Decimater::ModQuadricT<OMesh>::Handle quadric;
  dec.add(quadric);
  dec.module(quadric).unset_max_err();
  // No collapse may flip a face normal by more than 60 degrees or create a needle (aspect ratio above 10):
  // the remesher refines the result, and slivers in the base become slivers in every level.
  OpenMesh::Decimater::ModNormalFlippingT<OMesh>::Handle flipping;
  dec.add(flipping);
  dec.module(flipping).set_max_normal_deviation(60.0);
  OpenMesh::Decimater::ModAspectRatioT<OMesh>::Handle aspect;
  dec.add(aspect);
  dec.module(aspect).set_aspect_ratio(10.0);
  dec.module(aspect).set_binary(true);
}

Mesh decimate_to(const Mesh& mesh, int target_vertices, Progress& progress) {
  OMesh om = to_openmesh(mesh);
  progress.check();
  om.request_face_normals();
  om.update_face_normals();
  OMeshDecimater dec(om);
  add_guarded_quadric(dec);
  if (!dec.initialize()) throw Error("the OpenMesh decimater failed to initialise");
  dec.decimate_to(static_cast<size_t>(std::max(4, target_vertices)));
  om.garbage_collection();
  progress.check();
  Mesh out;
  from_openmesh(om, out);
  return out;
}

void simplify(Mesh& mesh, double ratio, Progress& progress) {
  mesh = decimate_to(mesh, static_cast<int>(ratio * mesh.num_vertices()), progress);
}

}  // namespace hwm
