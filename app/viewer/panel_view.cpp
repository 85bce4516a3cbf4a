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
  ImGui::TextUnformatted("view");
  for (const char* p : {"front", "back", "left", "right", "top", "bottom"}) {
    ImGui::SameLine();
    if (ImGui::SmallButton(p)) view_preset(p);
  }
  tooltip("Camera presets: the mesh seen from the front (+z towards you), back, left, right, top or bottom, fitted");
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.35f);
  ImGui::SliderInt("scale##shot", &shot_scale_, 1, 4);
  tooltip("The screenshot is the 3D area as shown (both parts side by side, colour bars, labels), this many times its size on screen");
  ImGui::SameLine();
  ImGui::Checkbox("transparent", &transparent_);
  ImGui::SameLine();
  if (button("Screenshot...")) {
    browser_save_ = kBrowseScreenshot;
    std::error_code ec;
    const fs::path dir = shot_dir_.empty() ? fs::current_path(ec) : fs::path(shot_dir_);
    std::string name;
    do name = "hwm_screenshot_" + std::to_string(++shots_) + ".png";
    while (fs::exists(dir / name, ec) && shots_ < 100000);
    browser_.open(FileBrowser::Mode::kSave, "Save the screenshot (PNG)", dir.string(), name,
                  "PNG, the 3D area as shown, at the scale set beside the button");
  }
  if (layout_.size() && layout_.front().area[2] > 0)
    ImGui::TextDisabled("  %d x %d pixels", (layout_.back().area[0] + layout_.back().area[2] - layout_.front().area[0]) * shot_scale_,
                        layout_.front().area[3] * shot_scale_);
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.35f);
  if (ImGui::SliderFloat("UI scale", &ui_scale_, 0.75f, 2.5f, "%.2f")) ui_scale_dirty_ = true;
  tooltip("Text and widget size (high-DPI screens); remembered with the window size. --ui-scale S on the command line");
}

}  // namespace hwm::app
