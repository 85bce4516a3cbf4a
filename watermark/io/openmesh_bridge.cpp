#include "io/openmesh_bridge.h"

#include "core/error.h"

namespace hwm {

bool from_openmesh(const OMesh& om, Mesh& m, int* bad_face) {
  m = Mesh{};
  m.points.reserve(om.n_vertices());
  for (auto v : om.vertices()) {
    const auto& p = om.point(v);
    m.points.push_back({p[0], p[1], p[2]});
  }
  m.faces.reserve(om.n_faces());
  for (auto f : om.faces()) {
    Tri t{};
    int k = 0;
    for (auto v : om.fv_range(f)) {
      if (k < 3) t[k] = v.idx();
      ++k;
    }
    if (k != 3) {
      if (bad_face) *bad_face = k;
      return false;
    }
    m.faces.push_back(t);
  }
  return true;
}

OMesh to_openmesh(const Mesh& m) {
  OMesh om;
  om.reserve(m.points.size(), m.points.size() * 3, m.faces.size());
  std::vector<OMesh::VertexHandle> vh;
  vh.reserve(m.points.size());
  for (const Vec3& p : m.points) vh.push_back(om.add_vertex(OMesh::Point(p.x, p.y, p.z)));
  for (const Tri& t : m.faces)
    if (!om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]).is_valid())
      throw MeshError("the mesh is not a manifold triangle mesh (OpenMesh refused a face)");
  return om;
}

}  // namespace hwm
