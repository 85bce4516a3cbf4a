// The surface measures of the informed extraction (informed/surface_geometry.h).
#include "informed/surface_geometry.h"

#include <algorithm>

#include "core/error.h"

namespace hwm::informed_detail {

Moments surface_moments(const Mesh& m, const std::string& what) {
  Moments r;
  Vec3 weighted;
  for (const Tri& f : m.faces) {
    const Vec3 a = m.points[f[0]], b = m.points[f[1]], c = m.points[f[2]];
    const double A = 0.5 * norm(cross(b - a, c - a));
    r.area += A;
    weighted += (a + b + c) * (A / 3);
  }
  if (!(r.area > 0)) throw MeshError(what + ": no triangle with area, nothing to register");
  r.centroid = weighted / r.area;
  double second = 0;
  for (const Tri& f : m.faces) {
    const Vec3 a = m.points[f[0]], b = m.points[f[1]], c = m.points[f[2]];
    const double A = 0.5 * norm(cross(b - a, c - a));
    const Vec3 g = (a + b + c) / 3.0;
    // \int |x - m|^2 dA over a triangle: A |g - m|^2 + A/12 (|a - g|^2 + |b - g|^2 + |c - g|^2).
    second += A * (dot(g - r.centroid, g - r.centroid) +
                   (dot(a - g, a - g) + dot(b - g, b - g) + dot(c - g, c - g)) / 12);
  }
  r.radius = std::sqrt(second / r.area);
  return r;
}

std::vector<float> relative_floats(const Mesh& m, const Vec3& origin,
                                   const std::function<Vec3(const Vec3&)>& map) {
  std::vector<float> pf(3 * m.points.size());
  for (size_t i = 0; i < m.points.size(); ++i) {
    const Vec3 p = (map ? map(m.points[i]) : m.points[i]) - origin;
    pf[3 * i] = static_cast<float>(p.x), pf[3 * i + 1] = static_cast<float>(p.y), pf[3 * i + 2] = static_cast<float>(p.z);
  }
  return pf;
}

RayScene::RayScene(const Mesh& m, const Vec3& origin) : device_(rtcNewDevice(nullptr)) {
  if (!device_) throw Error("Embree: no device (" + std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), m.points.size()));
  auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                           3 * sizeof(unsigned), m.faces.size()));
  const std::vector<float> pf = relative_floats(m, origin);
  std::copy(pf.begin(), pf.end(), v);
  for (size_t f = 0; f < m.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) t[3 * f + k] = static_cast<unsigned>(m.faces[f][k]);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene_, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(scene_);
}

RayScene::Hit RayScene::cast(const Vec3& from, const Vec3& dir) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(from.x), rh.ray.org_y = static_cast<float>(from.y);
  rh.ray.org_z = static_cast<float>(from.z);
  rh.ray.dir_x = static_cast<float>(dir.x), rh.ray.dir_y = static_cast<float>(dir.y);
  rh.ray.dir_z = static_cast<float>(dir.z);
  rh.ray.tnear = 0;
  rh.ray.tfar = INFINITY;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.t = rh.ray.tfar;
  h.prim = rh.hit.primID;
  h.u = rh.hit.u;
  h.w = rh.hit.v;
  return h;
}

}  // namespace hwm::informed_detail
