// Keyboard shortcuts and the help window (docs/viewer.md lists the same).
#include "viewer/viewer_impl.h"

namespace hwm::app {

void Viewer::handle_keys() {
  const ImGuiIO& io = ImGui::GetIO();
  const bool ctrl = io.KeyCtrl;
  // Ctrl+Q quits from anywhere; nothing else acts while a field has the keyboard or a dialog, a drop-down or
  // the error message is open (a number typed there used to change the map behind it).
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) return shortcut("ctrl+q");
  if (io.WantTextInput || ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId) || browser_.is_open()) return;
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) shortcut("ctrl+o");
  else if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) shortcut("ctrl+s");
  else if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) shortcut(io.KeyShift ? "ctrl+y" : "ctrl+z");
  else if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false)) shortcut("ctrl+y");
  else if (ctrl) return;
  if (ImGui::IsKeyPressed(GLFW_KEY_F, false)) shortcut("f");
  if (ImGui::IsKeyPressed(GLFW_KEY_HOME, false)) shortcut("home");
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) shortcut("space");
  if (ImGui::IsKeyPressed(GLFW_KEY_W, false)) shortcut("w");
  if (ImGui::IsKeyPressed(GLFW_KEY_F1, false)) shortcut("f1");
  for (int d = 0; d <= 9; ++d)
    if (ImGui::IsKeyPressed(GLFW_KEY_0 + d, false) || ImGui::IsKeyPressed(GLFW_KEY_KP_0 + d, false))
      shortcut(std::string(1, static_cast<char>('0' + d)));
}

void Viewer::shortcut(const std::string& k) {
  if (k == "ctrl+o") {
    browse_open();
  } else if (k == "ctrl+s") {
    if (!versions_[left_version_].mesh) return log_error("nothing to save");
    browse_save(left_version_);
  } else if (k == "ctrl+q") {
    quit_ = true;
  } else if (k == "ctrl+z") {
    undo_params();
  } else if (k == "ctrl+y") {
    redo_params();
  } else if (k == "f") {
    fit_pending_ = true;
  } else if (k == "home") {
    camera_ = engine::Camera{};
    fit_pending_ = true;
  } else if (k == "space") {
    if (left_version_ != kOriginal) left_version_ = kOriginal;
    else if (versions_[kWatermarked].mesh) left_version_ = kWatermarked;
  } else if (k == "w") {
    wireframe_ = !wireframe_;
  } else if (k == "f1") {
    show_help_ = !show_help_;
  } else if (k.size() == 1 && k[0] >= '0' && k[0] <= '9' && k[0] - '0' < kMapCount) {
    map_ = kMapNames[k[0] - '0'];
  } else {
    throw InvalidParameter("unknown shortcut \"" + k + "\" (docs/viewer.md lists them)");
  }
}

void Viewer::draw_help() {
  ImGui::SetNextWindowSize(ImVec2(560, 360), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(panel_width_) + 20, 20), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Help (F1)", &show_help_)) return ImGui::End();
  ImGui::TextUnformatted("Mouse");
  for (const char* line : {"left drag: rotate (arcball); right or middle drag: pan; wheel: zoom",
                           "click on a mesh: pick its nearest vertex (the Results panel reads it out: level, map values, why it is invalid)",
                           "shift+click on the mesh (or Pick in the Attack panel, then click): also the local attack's centre",
                           "drop a mesh file on the window: open it"}) {
    ImGui::Bullet();
    wrappedf("%s", line);
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Keys (not while typing in a field)");
  if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_SizingStretchProp)) {
    ImGui::TableSetupColumn("key", ImGuiTableColumnFlags_WidthFixed, 70);
    ImGui::TableSetupColumn("what", ImGuiTableColumnFlags_WidthStretch);
    for (const Shortcut& s : kShortcuts) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn(), ImGui::TextUnformatted(s.key);
      ImGui::TableNextColumn(), wrappedf("%s", s.what);
    }
    ImGui::EndTable();
  }
  ImGui::Separator();
  wrappedf("Every parameter's meaning and range: its field's tooltip, docs/parameters.md; the viewer: docs/viewer.md");
  ImGui::End();
}

}  // namespace hwm::app
