// The triangle mesh type of the GL-free library: indexed faces over double-precision points, in the
// file's vertex and face order. Validation turns every problem a file can have into a MeshError.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/vec3.h"

namespace hwm {

using Tri = std::array<int, 3>;

struct Mesh {
  std::vector<Vec3> points;
  std::vector<Tri> faces;
  // Optional per-vertex RGB colours (written to PLY/OFF/OBJ when present).
  std::vector<std::array<std::uint8_t, 3>> colors;

  int num_vertices() const { return static_cast<int>(points.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
};

// A triangle's normal scaled by twice its area, oriented by its winding (not normalised).
inline Vec3 face_normal(std::span<const Vec3> points, const Tri& t) {
  return cross(points[t[1]] - points[t[0]], points[t[2]] - points[t[0]]);
}
inline Vec3 face_normal(const Mesh& m, const Tri& t) { return face_normal(m.points, t); }

// Whether b has a's connectivity: as many vertices and the same faces in the same order (so per-vertex fields,
// a hierarchy or MSDM's vertex correspondence of one apply to the other).
bool same_connectivity(const Mesh& a, const Mesh& b);

struct BoundingBox {
  Vec3 min, max;
  Vec3 center() const { return midpoint(min, max); }
  double diagonal() const { return norm(max - min); }
};

BoundingBox bounding_box(const std::vector<Vec3>& points);

// Area-weighted unit vertex normals (the zero vector where the incident faces have no area).
std::vector<Vec3> vertex_normals(const std::vector<Vec3>& points, const std::vector<Tri>& faces);

// Throws MeshError naming `name` and the first problem: empty mesh, non-finite coordinates, face index out
// of range, degenerate face (repeated vertex), an edge with more than two faces or used twice in the same
// direction (non-manifold or inconsistently oriented), a vertex whose faces form more than one fan
// (non-manifold vertex), an isolated vertex, a coordinate beyond kMaxCoordinate. `opposites`, when given,
// receives the opposite half-edge table the check built (for analyze(), which then need not build it again).
void validate_mesh(const Mesh& mesh, const std::string& name, std::vector<int>* opposites = nullptr);
// The same, with the per-vertex checks (the last, a third of the time) run beside `meanwhile`, which gets the
// opposite half-edge table once every other check has passed (hwm embed's analysis starts there).
// `meanwhile` may move the mesh's arrays away: nothing reads them after the edge checks. A problem of the
// mesh is thrown first, then what `meanwhile` threw, so the errors are validate_mesh's. `outgoing`, when given,
// receives each vertex's outgoing half-edge as Topology::out gives it (for Hierarchy::outgoing).
void validate_mesh(const Mesh& mesh, const std::string& name, const std::function<void(std::vector<int>)>& meanwhile,
                   std::vector<int>* outgoing = nullptr);
// The part of validate_mesh that a triangle soup must pass too (the suspect of an informed extraction may be
// non-manifold): vertices and faces present, every coordinate finite and at most kMaxCoordinate in magnitude.
inline constexpr double kMaxCoordinate = 1e150;
void validate_soup(const Mesh& mesh, const std::string& name);

}  // namespace hwm
