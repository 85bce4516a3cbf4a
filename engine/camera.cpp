#include "engine/camera.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hwm::engine {

namespace {

glm::vec3 arcball_point(glm::vec2 p) {
  const float d = glm::dot(p, p);
  if (d <= 0.5f) return {p.x, p.y, std::sqrt(1.0f - d)};
  return glm::normalize(glm::vec3(p.x, p.y, 0.5f / std::sqrt(d)));  // hyperbolic sheet outside the ball
}

}  // namespace

void Camera::fit(const glm::vec3& lo, const glm::vec3& hi, float aspect, float margin) {
  target = 0.5f * (lo + hi);
  radius = std::max(0.5f * glm::length(hi - lo), 1e-6f);
  // The half-extents of the view as projection() makes them: fov_deg spans the narrower side, so in a tall
  // viewport (side by side) the height is the wider one. (Taking fov_deg as the height there framed the mesh
  // 1 / aspect times too far away: Home and F shrank both halves.)
  const float a = std::max(aspect, 1e-3f), t = std::tan(glm::radians(fov_deg) * 0.5f) * (1 - margin);
  const float ty = a < 1 ? t / a : t, tx = a < 1 ? t : t * a;
  const glm::mat3 r = glm::mat3_cast(rotation);
  float d = 0;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 corner((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    const glm::vec3 c = r * (corner - target);  // camera space, the eye on +z at `distance`
    d = std::max({d, c.z + std::abs(c.x) / tx, c.z + std::abs(c.y) / ty});
  }
  distance = std::clamp(d, radius * 0.05f, radius * 100.0f);
}

void Camera::rotate(const glm::vec2& from, const glm::vec2& to) {
  const glm::vec3 a = arcball_point(from), b = arcball_point(to);
  const glm::vec3 axis = glm::cross(a, b);
  const float len = glm::length(axis);
  if (len < 1e-7f) return;
  const float angle = std::atan2(len, glm::dot(a, b)) * 2.0f;
  rotation = glm::normalize(glm::angleAxis(angle, axis / len) * rotation);
}

void Camera::orbit(float yaw_deg, float pitch_deg) {
  rotation = glm::normalize(glm::angleAxis(glm::radians(pitch_deg), glm::vec3(1, 0, 0)) *
                            glm::angleAxis(glm::radians(yaw_deg), glm::vec3(0, 1, 0)) * rotation);
}

void Camera::pan(const glm::vec2& d, float aspect) {
  const float h = distance * std::tan(glm::radians(fov_deg) * 0.5f);
  const glm::mat3 inv = glm::mat3_cast(glm::conjugate(rotation));
  target -= inv * glm::vec3(d.x * h * aspect, d.y * h, 0.0f);
}

void Camera::zoom(float factor) { distance = std::clamp(distance / factor, radius * 0.05f, radius * 100.0f); }

glm::mat4 Camera::view() const {
  return glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -distance)) * glm::mat4_cast(rotation) *
         glm::translate(glm::mat4(1.0f), -target);
}

glm::mat4 Camera::projection(float aspect) const {
  const float n = std::max(distance - 2.0f * radius, distance * 0.01f), f = distance + 2.0f * radius;
  // fov_deg spans the narrower side, so a framed mesh fits in tall (side-by-side) viewports too.
  float fovy = glm::radians(fov_deg);
  if (aspect < 1) fovy = 2.0f * std::atan(std::tan(fovy * 0.5f) / aspect);
  return glm::perspective(fovy, aspect, n, f);
}

glm::vec3 Camera::eye() const { return target + glm::mat3_cast(glm::conjugate(rotation)) * glm::vec3(0, 0, distance); }

nlohmann::json Camera::to_json() const {
  return {{"target", {target.x, target.y, target.z}},
          {"distance", distance},
          {"rotation", {rotation.w, rotation.x, rotation.y, rotation.z}},
          {"fov_deg", fov_deg},
          {"radius", radius}};
}

void Camera::from_json(const nlohmann::json& j) {
  try {
    Camera c = *this;
    if (j.contains("target")) c.target = {j["target"][0].get<float>(), j["target"][1].get<float>(), j["target"][2].get<float>()};
    if (j.contains("distance")) c.distance = j["distance"].get<float>();
    if (j.contains("rotation"))
      c.rotation = glm::normalize(glm::quat(j["rotation"][0].get<float>(), j["rotation"][1].get<float>(),
                                            j["rotation"][2].get<float>(), j["rotation"][3].get<float>()));
    if (j.contains("fov_deg")) c.fov_deg = j["fov_deg"].get<float>();
    if (j.contains("radius")) c.radius = j["radius"].get<float>();
    if (!(c.distance > 0) || !(c.fov_deg > 0 && c.fov_deg < 180) || !(c.radius > 0))
      throw std::invalid_argument("distance, fov_deg and radius must be positive");
    *this = c;
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("malformed camera: ") + e.what());
  }
}

}  // namespace hwm::engine
