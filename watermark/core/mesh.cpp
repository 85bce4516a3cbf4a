#include "core/mesh.h"

#include <tbb/parallel_invoke.h>

#include <cmath>
#include <exception>
#include <limits>

#include "core/error.h"
#include "core/parallel.h"
#include "core/topology.h"

namespace hwm {

BoundingBox bounding_box(const std::vector<Vec3>& points) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  BoundingBox b{{inf, inf, inf}, {-inf, -inf, -inf}};
  for (const Vec3& p : points) {
    for (int i = 0; i < 3; ++i) {
      if (p[i] < b.min[i]) b.min[i] = p[i];
      if (p[i] > b.max[i]) b.max[i] = p[i];
    }
  }
  if (points.empty()) b = {};
  return b;
}

std::vector<Vec3> vertex_normals(const std::vector<Vec3>& points, const std::vector<Tri>& faces) {
  std::vector<Vec3> n(points.size());
  for (const Tri& f : faces) {
    const Vec3 fn = face_normal(points, f);  // twice the area
    for (int v : f) n[v] += fn;
  }
  for (Vec3& v : n) {
    const double len = norm(v);
    v = len > 0 ? v / len : Vec3{};
  }
  return n;
}

void validate_mesh(const Mesh& mesh, const std::string& name, std::vector<int>* opposites) {
  validate_soup(mesh, name);
  Topology topo;
  const TopologyIssue issue = topo.build(mesh.faces, mesh.num_vertices(), true);
  if (issue.kind != TopologyIssue::kNone) throw MeshError(name + ": " + issue.describe());
  if (opposites) *opposites = topo.take_opposites();
}

void validate_mesh(const Mesh& mesh, const std::string& name, const std::function<void(std::vector<int>)>& meanwhile,
                   std::vector<int>* outgoing) {
  validate_soup(mesh, name);
  Topology topo;
  TopologyIssue issue = topo.pair(mesh.faces, mesh.num_vertices());
  if (issue.kind != TopologyIssue::kNone) throw MeshError(name + ": " + issue.describe());
  // The topology's problem, if any, is the error reported first.
  run_beside(
      [&] {
        issue = topo.finish(true);
        if (issue.kind != TopologyIssue::kNone) throw MeshError(name + ": " + issue.describe());
      },
      [&] { meanwhile(topo.opposites()); });
  if (outgoing) *outgoing = topo.take_out();
}

void validate_soup(const Mesh& mesh, const std::string& name) {
  if (mesh.points.empty()) throw MeshError(name + ": empty mesh (no vertices)");
  if (mesh.faces.empty()) throw MeshError(name + ": no faces");
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Vec3& p = mesh.points[v];
    if (!is_finite(p)) throw MeshError(name + ": vertex " + std::to_string(v) + " has a NaN or infinite coordinate");
    // Squared lengths of larger coordinates overflow to infinity (found by fuzzing: NaN quantisation steps).
    if (std::abs(p.x) > kMaxCoordinate || std::abs(p.y) > kMaxCoordinate || std::abs(p.z) > kMaxCoordinate)
      throw MeshError(name + ": vertex " + std::to_string(v) + " has a coordinate beyond 1e150 in magnitude, which " +
                      "hwm cannot measure (its squares overflow); rescale the mesh");
  }
}

bool same_connectivity(const Mesh& a, const Mesh& b) { return a.points.size() == b.points.size() && a.faces == b.faces; }

}  // namespace hwm
