// The View panel: versions, side by side, map, colormap and range, shading, camera and screenshots.
#include "viewer/viewer_impl.h"

namespace hwm::app {

void Viewer::draw_view() {
  ImGui::Combo("left", &left_version_, kVersionNames, kVersionCount);
  ImGui::Checkbox("side by side", &side_by_side_);
  if (side_by_side_) ImGui::Combo("right", &right_version_, kVersionNames, kVersionCount);
  int mi = 0;
  for (int i = 0; i < kMapCount; ++i)
    if (map_ == kMapNames[i]) mi = i;
  if (ImGui::Combo("map", &mi, kMapNames, kMapCount)) map_ = kMapNames[mi];
  tooltip("Per-vertex displacement of each mark and of all three (Fig. 9), the fragile authentication map (Fig. 12), the distance of an attacked mesh, or the local MSDM (with MSDM / MSDM2 on)");
  int cm = static_cast<int>(colormap_);
  if (ImGui::Combo("colormap", &cm, "viridis\0plasma\0coolwarm\0")) colormap_ = static_cast<engine::Colormap>(cm);
  int rm = static_cast<int>(range_.mode);
  if (ImGui::Combo("range", &rm, "auto\0fixed\0symmetric\0")) {
    set_range_mode(static_cast<engine::ScalarRange::Mode>(rm));
  }
  if (range_.mode == engine::ScalarRange::Mode::kFixed) {
    if (ImGui::InputFloat("min", &range_.lo, 0, 0, "%.4g")) range_dirty_ = true;
    if (ImGui::InputFloat("max", &range_.hi, 0, 0, "%.4g")) range_dirty_ = true;
  }
  ImGui::Checkbox("flat", &flat_);
  ImGui::SameLine();
  ImGui::Checkbox("wireframe", &wireframe_);
  ImGui::SameLine();
  ImGui::Checkbox("colour bar", &colorbar_);
  if (ImGui::Button("Fit")) fit_pending_ = true;
  ImGui::SameLine();
  if (ImGui::Button("Save camera")) {
    try {
      write_file_atomically("camera.json", camera_.to_json().dump(2) + "\n");
      log("camera saved to camera.json");
    } catch (const std::exception& e) {
      log_error(e.what());
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Load camera")) {
    try {
      camera_.from_json(json::parse(read_file("camera.json")));
      log("camera restored from camera.json");
    } catch (const std::exception& e) {
      log_error(std::string("camera.json: ") + e.what());
    }
  }
  ImGui::InputInt2("shot size", shot_size_);
  ImGui::Checkbox("transparent", &transparent_);
  ImGui::SameLine();
  if (ImGui::Button("Screenshot")) {
    const std::string p = "hwm_screenshot_" + std::to_string(++shots_) + ".png";
    screenshot(p, std::clamp(shot_size_[0], 16, 8192), std::clamp(shot_size_[1], 16, 8192));
  }
}

}  // namespace hwm::app
