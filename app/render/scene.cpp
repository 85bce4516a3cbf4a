#include "render/scene.h"

#include "cli/json_values.h"
#include "core/error.h"

#include <algorithm>
#include <iterator>
#include <set>
#include <stdexcept>

namespace hwm::app {

void upload_mesh(engine::MeshRenderer& r, const Mesh& mesh) {
  std::vector<float> pos(3 * mesh.points.size());
  for (size_t i = 0; i < mesh.points.size(); ++i)
    for (int k = 0; k < 3; ++k) pos[3 * i + k] = static_cast<float>(mesh.points[i][k]);
  std::vector<unsigned> idx(3 * mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) idx[3 * f + k] = static_cast<unsigned>(mesh.faces[f][k]);
  r.set_mesh(pos, idx);
}

std::vector<unsigned> coarse_proxy(const Hierarchy& h, size_t max_faces) {
  if (h.levels.empty() || h.levels[0].faces.size() <= max_faces) return {};
  int j = 1;
  while (j <= h.num_levels() && h.levels[j].faces.size() > max_faces) ++j;
  if (j > h.num_levels()) return {};
  // Level j's vertex i is level j - 1's vertex details[j].even[i], and so on down to level 0.
  std::vector<int> to_fine(h.levels[j].points.size());
  for (size_t i = 0; i < to_fine.size(); ++i) {
    int v = static_cast<int>(i);
    for (int k = j; k >= 1; --k) v = h.details[k].even[v];
    to_fine[i] = v;
  }
  std::vector<unsigned> idx;
  idx.reserve(3 * h.levels[j].faces.size());
  for (const Tri& t : h.levels[j].faces)
    for (int k = 0; k < 3; ++k) idx.push_back(static_cast<unsigned>(to_fine[t[k]]));
  return idx;
}

std::string map_title(const std::string& map) {
  if (map == "robust") return "robust displacement";
  if (map == "high_capacity") return "high-capacity displacement";
  if (map == "fragile") return "fragile displacement";
  if (map == "total") return "displacement, all marks";
  if (map == "authentication") return "authentication";
  if (map == "distance") return "distance to watermarked";
  if (map == "msdm") return "local MSDM";
  if (map == "informed_distance") return "distance to the suspect surface";
  if (map == "erased") return "erased (no suspect surface)";
  if (map == "texture") return "base colour (texture at the vertices)";
  return map;
}

std::string map_unit(const std::string& map) {
  if (map == "robust" || map == "high_capacity" || map == "fragile" || map == "total" || map == "distance" ||
      map == "informed_distance")
    return "mesh units";
  if (map == "msdm") return "0 (same) to 1";
  if (map == "erased") return "1 erased, 0 kept";
  return "";
}

RenderSpec render_spec_from_json(const nlohmann::json& j) {
  static const std::set<std::string> known = {"file", "version", "map", "colormap", "range", "flat", "wireframe",
                                              "colorbar", "transparent", "width", "height", "camera", "yaw",
                                              "pitch", "zoom", "background", "light", "base_color"};
  for (const auto& [k, v] : j.items())
    if (!known.count(k)) throw InvalidParameter("unknown render option \"" + k + "\"", k);
  RenderSpec s;
  try {
    s.file = j.at("file").get<std::string>();
    s.version = j.value("version", s.version);
    s.map = j.value("map", s.map);
    static const std::set<std::string> maps(std::begin(kMapNames), std::end(kMapNames));
    if (!maps.count(s.map)) throw InvalidParameter("unknown map \"" + s.map + "\"", "map");
    try {
      s.style.colormap = engine::colormap_from_name(j.value("colormap", s.map == "authentication" ? "authentication" : "viridis"));
    } catch (const std::invalid_argument& e) {  // engine/'s error
      throw InvalidParameter(e.what(), "colormap");
    }
    if (s.map == "authentication") s.style.colormap = engine::Colormap::kAuthentication;
    if (j.contains("range")) {
      const auto& r = j["range"];
      if (r.is_string() && r == "auto") s.range.mode = engine::ScalarRange::Mode::kAuto;
      else if (r.is_string() && r == "symmetric") s.range.mode = engine::ScalarRange::Mode::kSymmetric;
      else if (r.is_array() && r.size() == 2) {
        s.range.mode = engine::ScalarRange::Mode::kFixed;
        s.range.lo = cli::json_float(r[0], "range[0]"), s.range.hi = cli::json_float(r[1], "range[1]");
      } else throw InvalidParameter("range must be \"auto\", \"symmetric\" or [lo, hi]", "range");
    }
    s.style.flat = j.value("flat", false);
    s.style.wireframe = j.value("wireframe", false);
    s.style.colorbar = j.value("colorbar", s.map != "none" && !is_color_map(s.map));
    s.transparent = j.value("transparent", false);
    s.width = cli::json_int(j, "width", s.width, 16, 8192);
    s.height = cli::json_int(j, "height", s.height, 16, 8192);
    if (j.contains("camera")) s.camera = j["camera"];
    s.yaw = cli::json_float(j, "yaw", 0.0f), s.pitch = cli::json_float(j, "pitch", 0.0f);
    s.zoom = cli::json_float(j, "zoom", 1.0f);
    if (!(s.zoom > 0)) throw InvalidParameter("zoom must be positive", "zoom");
    if (j.contains("background")) {
      const auto& b = j["background"];
      for (int k = 0; k < 3; ++k) s.style.background[k] = cli::json_float(b.at(k), "background");
    }
    if (j.contains("base_color")) {  // the surface's colour where no map is shown, RGB in [0, 1]
      const auto& b = j["base_color"];
      for (int k = 0; k < 3; ++k) s.style.base_color[k] = std::clamp(cli::json_float(b.at(k), "base_color"), 0.0f, 1.0f);
    }
    if (j.contains("light")) {
      const std::string l = j["light"].get<std::string>();
      if (l != "headlight" && l != "fixed") throw InvalidParameter("light must be \"headlight\" or \"fixed\"", "light");
      s.style.headlight = l == "headlight";
    }
  } catch (const nlohmann::json::exception& e) {
    throw InvalidParameter(e.what());
  }
  s.style.scalars = s.map != "none" && !is_color_map(s.map);
  s.style.colors = is_color_map(s.map);
  if (s.style.colors) s.style.colorbar = false;
  s.style.colorbar_title = map_title(s.map);
  s.style.colorbar_unit = map_unit(s.map);
  return s;
}

engine::Camera spec_camera(engine::MeshRenderer& r, const RenderSpec& spec) {
  engine::Camera c;
  const auto lo = r.bbox_min(), hi = r.bbox_max();
  const float aspect = static_cast<float>(spec.width - r.offscreen_bar_strip(spec.style, spec.width, spec.height)) /
                       static_cast<float>(std::max(1, spec.height));
  c.fit({lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}, aspect);
  if (!spec.camera.is_null()) {
    c.from_json(spec.camera);
    return c;
  }
  // Turned first, then framed as it is seen (the mesh fills the part of the render left of the colour bar).
  c.orbit(spec.yaw, spec.pitch);
  c.fit({lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}, aspect);
  if (spec.zoom != 1) c.zoom(spec.zoom);
  return c;
}

}  // namespace hwm::app
