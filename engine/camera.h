// Trackball camera: orbit about a target (arcball, Shoemake 1992), pan, zoom, fit to a bounding box, and
// save / restore as JSON so renders can be reproduced exactly by --batch jobs.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

namespace hwm::engine {

class Camera {
 public:
  // Frames the box [lo, hi] as seen with the current rotation in a viewport of `aspect` (width / height):
  // centred on the box, the distance the nearest that keeps all 8 corners inside the field of view with a
  // margin of `margin` of the half-extent (so a mesh fills its viewport instead of its bounding sphere's).
  void fit(const glm::vec3& lo, const glm::vec3& hi, float aspect = 1.0f, float margin = 0.06f);
  // Arcball rotation between two points in normalised device coordinates ([-1, 1]^2, y up).
  void rotate(const glm::vec2& from_ndc, const glm::vec2& to_ndc);
  // Rotation about the view axes (degrees), for scripted views.
  void orbit(float yaw_deg, float pitch_deg);
  void pan(const glm::vec2& delta_ndc, float aspect);
  void zoom(float factor);  // > 1 moves closer

  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;
  glm::vec3 eye() const;

  nlohmann::json to_json() const;
  // Throws std::invalid_argument on a malformed object.
  void from_json(const nlohmann::json& j);

  glm::vec3 target{0.0f};
  float distance = 3.0f;
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // world to camera orientation
  float fov_deg = 35.0f;
  float radius = 1.0f;                          // of the framed box, for clipping planes
};

}  // namespace hwm::engine
