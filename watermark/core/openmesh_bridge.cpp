#include "core/openmesh_bridge.h"

#include <OpenMesh/Core/System/omstream.hh>

#include "core/error.h"

namespace hwm {

void quiet_openmesh() {
  // OpenMesh reports refused faces and decimater notes on its own streams, straight to the terminal; hwm
  // reports what matters in its own messages (MeshError below, the attacks' and remesher's results).
  static const bool done = [] {
    omerr().disable();
    omlog().disable();
    omout().disable();
    return true;
  }();
  (void)done;
}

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
  quiet_openmesh();
  OMesh om;
  om.reserve(m.points.size(), m.points.size() * 3, m.faces.size());
  std::vector<OMesh::VertexHandle> vh;
  vh.reserve(m.points.size());
  for (const Vec3& p : m.points) vh.push_back(om.add_vertex(OMesh::Point(p.x, p.y, p.z)));
  for (size_t f = 0; f < m.faces.size(); ++f) {
    const Tri& t = m.faces[f];
    if (!om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]).is_valid())
      throw MeshError("the mesh is not a manifold triangle mesh: face " + std::to_string(f) + " (" +
                      std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " + std::to_string(t[2]) +
                      ") makes a non-manifold edge or vertex");
  }
  return om;
}

}  // namespace hwm
