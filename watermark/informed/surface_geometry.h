// What the informed extraction measures on a surface without Open3D (informed/registration.cpp uses it):
// its area moments, its points as floats relative to an origin, and ray casting with Embree.
#pragma once

#include <embree3/rtcore.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace hwm::informed_detail {

// Area-weighted centroid and RMS radius of the surface (exact integrals over the triangles), so that neither
// depends on how densely the surface is sampled. Throws MeshError (naming `what`) for a surface without area.
struct Moments {
  Vec3 centroid;
  double radius = 0, area = 0;
};
Moments surface_moments(const Mesh& m, const std::string& what);

// `m`'s points (through `map`, when given) relative to `origin`, in float (Embree's precision), x y z per point.
std::vector<float> relative_floats(const Mesh& m, const Vec3& origin,
                                   const std::function<Vec3(const Vec3&)>& map = nullptr);

// The suspect's triangles for ray casting with Embree directly: Debian's Open3D 0.16 RaycastingScene reports
// no hit for any ray (CastRays, CountIntersections and TestOcclusions, even for one triangle), while its
// closest-point queries work (`resampled_by_ray` was 0 in every case). Coordinates relative to
// `origin`, in float as Open3D's were.
class RayScene {
 public:
  // Throws Error when Embree has no device.
  RayScene(const Mesh& m, const Vec3& origin);
  ~RayScene() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;
  struct Hit {
    double t = INFINITY;  // along the unit direction; infinite: no hit
    unsigned prim = 0;
    double u = 0, w = 0;  // p = (1 - u - w) v0 + u v1 + w v2
  };
  // Safe from several threads once built (Embree's queries are).
  Hit cast(const Vec3& from, const Vec3& dir) const;

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

}  // namespace hwm::informed_detail
