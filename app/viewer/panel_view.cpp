// The View panel: versions, side by side, map, colormap and range, shading, camera and screenshots.
#include "viewer/viewer_impl.h"

#include <cmath>

namespace hwm::app {

void Viewer::draw_view() {
  draw_versions_and_maps();
  draw_shading();
  draw_camera_controls();
  draw_screenshot_controls();
}

// The versions shown, the map, its colormap and range.
void Viewer::draw_versions_and_maps() {
  ImGui::Combo("left", &left_version_, kVersionNames, kVersionCount);
  ImGui::Checkbox("side by side", &side_by_side_);
  if (side_by_side_) ImGui::Combo("right", &right_version_, kVersionNames, kVersionCount);
  int mi = 0;
  for (int i = 0; i < kMapCount; ++i)
    if (map_ == kMapNames[i]) mi = i;
  if (ImGui::Combo("map", &mi, kMapNames, kMapCount)) map_ = kMapNames[mi];
  tooltip("Per-vertex displacement of each mark and of all three (Fig. 9), the fragile authentication map (Fig. 12), the distance of an attacked mesh, or the local MSDM (with MSDM / MSDM2 on)");
  static const engine::Colormap kMaps[] = {engine::Colormap::kViridis, engine::Colormap::kMagma, engine::Colormap::kPlasma,
                                           engine::Colormap::kTurbo, engine::Colormap::kCoolWarm};
  int cm = 0;
  for (int i = 0; i < 5; ++i)
    if (colormap_ == kMaps[i]) cm = i;
  if (ImGui::Combo("colormap", &cm, "viridis\0magma\0plasma\0turbo\0coolwarm (diverging)\0")) colormap_ = kMaps[cm];
  tooltip("viridis, magma and plasma are perceptually uniform; turbo is a rainbow with even steps; coolwarm is diverging (use it with the symmetric range)");
  int rm = static_cast<int>(range_.mode);
  if (ImGui::Combo("range", &rm, "auto\0fixed\0symmetric\0")) {
    set_range_mode(static_cast<engine::ScalarRange::Mode>(rm));
  }
  if (range_.mode == engine::ScalarRange::Mode::kFixed) {
    // Each end is refused when it would pass the other (the bar read backwards and the map vanished).
    double lo = range_.lo, hi = range_.hi;
    const float top = range_.hi, bottom = range_.lo;
    if (view_fields_.field("min", &lo, false, [top](double v) {
          return std::isfinite(v) && v < top ? std::string() : "min must be below max (" + field_text(top, false) + ")";
        }, "The value drawn with the colormap's first colour"))
      range_.lo = static_cast<float>(lo), range_dirty_ = true;
    if (view_fields_.field("max", &hi, false, [bottom](double v) {
          return std::isfinite(v) && v > bottom ? std::string() : "max must be above min (" + field_text(bottom, false) + ")";
        }, "The value drawn with the colormap's last colour"))
      range_.hi = static_cast<float>(hi), range_dirty_ = true;
  }
}

// The light, the surface and background colours, flat shading, the wireframe and the colour bar.
void Viewer::draw_shading() {
  int light = headlight_ ? 0 : 1;
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.35f);
  if (ImGui::Combo("light", &light, "headlight\0fixed\0")) headlight_ = light == 0;
  tooltip("headlight: from the eye, every visible face lit; fixed: from the upper left front of the scene, so turning the mesh shows its relief");
  ImGui::SameLine();
  ImGui::ColorEdit3("surface", base_color_.data(), ImGuiColorEditFlags_NoInputs);
  tooltip("The surface's colour where no map is shown");
  ImGui::SameLine();
  ImGui::ColorEdit3("background", background_.data(), ImGuiColorEditFlags_NoInputs);
  ImGui::Checkbox("flat", &flat_);
  ImGui::SameLine();
  ImGui::Checkbox("wireframe", &wireframe_);
  ImGui::SameLine();
  ImGui::Checkbox("colour bar", &colorbar_);
}

// Fit, save and load the camera, the presets.
void Viewer::draw_camera_controls() {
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
}

// The screenshot's scale, transparency and file, and the UI scale.
void Viewer::draw_screenshot_controls() {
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
