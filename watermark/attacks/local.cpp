// Local attacks of Fig. 12: a pull with smooth falloff and a rigid rotation of a region, both about the
// region centre's vertex normal (area-weighted face normals).
#include <cmath>
#include <numbers>

#include "attacks/attacks.h"
#include "core/error.h"

namespace hwm {

namespace {

Vec3 vertex_normal(const Mesh& mesh, int v) {
  Vec3 n;
  for (const Tri& t : mesh.faces)
    if (t[0] == v || t[1] == v || t[2] == v)
      n += face_normal(mesh.points, t);
  const Vec3 u = normalized(n);
  return norm2(u) > 0 ? u : Vec3{0, 0, 1};
}

void check_region(const Mesh& mesh, const Region& region) {
  if (region.center < 0 || region.center >= mesh.num_vertices())
    throw ParameterError("local attacks need --center VERTEX inside the mesh");
}

}  // namespace

void local_pull(Mesh& mesh, const Region& region, double distance) {
  check_region(mesh, region);
  const Vec3 c = mesh.points[region.center];
  const Vec3 n = vertex_normal(mesh, region.center);
  double radius = region.radius;
  if (!(radius > 0))  // explicit vertex set: the falloff spans its farthest vertex
    for (int v : region.vertices) radius = std::max(radius, norm(mesh.points[v] - c) * 1.0000001);
  for (int v : region.vertices) {
    const double t = radius > 0 ? norm(mesh.points[v] - c) / radius : 0;
    const double w = t < 1 ? (1 - t * t) * (1 - t * t) : 0;
    mesh.points[v] += n * (distance * w);
  }
}

void local_rotate(Mesh& mesh, const Region& region, double degrees) {
  check_region(mesh, region);
  const Vec3 c = mesh.points[region.center];
  const Vec3 k = vertex_normal(mesh, region.center);
  // The axis lies in the tangent plane (a nod of the part, as the rotated head of Fig. 12(d)); turning about
  // the normal itself would barely move a flat region.
  Vec3 t = cross(k, std::abs(k.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0});
  t = normalized(t);
  const double a = degrees * std::numbers::pi / 180, cs = std::cos(a), sn = std::sin(a);
  for (int v : region.vertices) {
    const Vec3 p = mesh.points[v] - c;
    mesh.points[v] = c + p * cs + cross(t, p) * sn + t * (dot(t, p) * (1 - cs));
  }
}

}  // namespace hwm
