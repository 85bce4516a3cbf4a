// The bridge between watermark/ meshes and engine/ buffers (the only place that knows both), and the
// render description shared by --batch jobs and the viewer's screenshot button.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "core/mesh.h"
#include "engine/camera.h"
#include "engine/renderer.h"
#include "wavelet/lazy_wavelet.h"

namespace hwm::app {

void upload_mesh(engine::MeshRenderer& r, const Mesh& mesh);

// The faces of the finest level of `h` that has at most `max_faces` of them, as indices of level 0's vertices:
// the viewer draws them over the full-resolution vertices while the camera moves. Empty when
// level 0 itself has no more faces than that, or when no level is that coarse.
std::vector<unsigned> coarse_proxy(const Hierarchy& h, size_t max_faces);

// A render request: which scalar map, colormap and range, shading, size and camera.
struct RenderSpec {
  std::string file;
  std::string version = "watermarked";
  std::string map = "none";  // one of kMapNames
  engine::RenderStyle style;
  engine::ScalarRange range;
  int width = 800, height = 600;
  bool transparent = false;
  nlohmann::json camera;       // a saved camera, or null to fit the mesh
  float yaw = 0, pitch = 0, zoom = 1;
};
// Throws InvalidParameter naming the field (its path in field()).
RenderSpec render_spec_from_json(const nlohmann::json& j);
// Frames the renderer's mesh, then applies spec.camera or yaw / pitch / zoom.
engine::Camera spec_camera(engine::MeshRenderer& r, const RenderSpec& spec);
// The per-vertex maps a view can show (the viewer's map list, a render's "map").
inline constexpr const char* kMapNames[] = {"none",  "robust",         "high_capacity", "fragile",
                                            "total", "authentication", "distance",      "msdm",
                                            "informed_distance", "erased", "texture"};
inline constexpr int kMapCount = sizeof(kMapNames) / sizeof(kMapNames[0]);
std::string map_title(const std::string& map);
// "texture": the file's base colour per vertex (three floats per vertex, MeshRenderer::set_colors), not a
// scalar through a colormap.
inline bool is_color_map(const std::string& map) { return map == "texture"; }
// The unit of a map's values, for the colour bar: "mesh units" for displacements and distances, "0 to 1"
// for MSDM, empty for categorical maps.
std::string map_unit(const std::string& map);

}  // namespace hwm::app
