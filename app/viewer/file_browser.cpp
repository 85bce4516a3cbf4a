#include "viewer/file_browser.h"

#include <imgui.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "io/atomic_file.h"
#include "viewer/widgets.h"

namespace hwm::app {

namespace fs = std::filesystem;

bool is_mesh_file(const fs::path& p) {
  std::string name = p.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) name.resize(name.size() - 3);
  for (const std::string ext : {".obj", ".off", ".ply", ".stl", ".glb", ".gltf"})
    if (name.size() > ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0) return true;
  return false;
}

void FileBrowser::open(Mode mode, const std::string& title, const std::string& start_dir, const std::string& name,
                       const std::string& hint) {
  mode_ = mode;
  title_ = title;
  hint_ = hint;
  std::error_code ec;
  dir_ = start_dir.empty() ? fs::current_path(ec) : fs::path(start_dir);
  if (!fs::is_directory(dir_, ec)) dir_ = dir_.parent_path();
  if (dir_.empty()) dir_ = ".";
  std::snprintf(name_, sizeof name_, "%s", name.c_str());
  error_.clear();
  open_ = just_opened_ = true;
  refresh();
}

void FileBrowser::refresh() {
  entries_.clear();
  std::error_code ec;
  for (fs::directory_iterator it(dir_, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end;
       it.increment(ec)) {
    if (it->path().filename().string().starts_with(".")) continue;
    std::error_code e2;
    if (it->is_directory(e2) || all_files_ || is_mesh_file(it->path())) entries_.push_back(*it);
  }
  if (ec) error_ = dir_.string() + ": " + ec.message();
  std::sort(entries_.begin(), entries_.end(), [](const auto& a, const auto& b) {
    std::error_code e;
    const bool da = a.is_directory(e), db = b.is_directory(e);
    if (da != db) return da;
    return a.path().filename() < b.path().filename();
  });
}

std::optional<std::string> FileBrowser::draw() {
  if (!open_) return std::nullopt;
  if (just_opened_) {
    ImGui::OpenPopup(title_.c_str());
    just_opened_ = false;
  }
  std::optional<std::string> chosen;
  ImGui::SetNextWindowSize(ImVec2(620, 480), ImGuiCond_Appearing);
  if (ImGui::BeginPopupModal(title_.c_str(), &open_)) {
    ImGui::TextUnformatted(fs::absolute(dir_).string().c_str());
    if (ImGui::Button("Up")) {
      dir_ = fs::absolute(dir_).parent_path();
      refresh();
    }
    ImGui::SameLine();
    if (ImGui::Checkbox("all files", &all_files_)) refresh();
    ImGui::BeginChild("entries", ImVec2(0, -3.2f * ImGui::GetFrameHeightWithSpacing()), true);
    for (const auto& e : entries_) {
      std::error_code ec;
      const bool is_dir = e.is_directory(ec);
      const std::string label = (is_dir ? "[dir] " : "") + e.path().filename().string();
      if (ImGui::Selectable(label.c_str(), false, ImGuiSelectableFlags_AllowDoubleClick)) {
        if (is_dir) {
          dir_ = e.path();
          refresh();
          break;
        }
        std::snprintf(name_, sizeof name_, "%s", e.path().filename().string().c_str());
        if (ImGui::IsMouseDoubleClicked(0) && mode_ == Mode::kOpen) chosen = e.path().string();
      }
    }
    ImGui::EndChild();
    // The name field has the keyboard from the start, its text selected: type a name, or press Enter.
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    const bool entered = ImGui::InputText("file", name_, sizeof name_,
                                          ImGuiInputTextFlags_EnterReturnsTrue | ImGuiInputTextFlags_AutoSelectAll);
    remember_item("file");
    ImGui::SameLine();
    const char* verb = mode_ == Mode::kOpen ? "Open" : "Save";
    if ((button(verb) || entered) && name_[0]) chosen = (dir_ / name_).string();
    ImGui::SameLine();
    if (button("Cancel##browser") || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false)) {
      open_ = false;
      ImGui::CloseCurrentPopup();
    }
    if (!hint_.empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
      wrapped(hint_);
      ImGui::PopStyleColor();
    }
    if (!error_.empty()) ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "%s", error_.c_str());
    if (chosen) {
      open_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
  return chosen;
}

RecentFiles::RecentFiles() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  if (xdg && *xdg) path_ = std::string(xdg) + "/hwm/recent.json";
  else if (home && *home) path_ = std::string(home) + "/.config/hwm/recent.json";
  if (path_.empty()) return;
  try {
    const auto j = nlohmann::json::parse(read_file(path_));
    for (const auto& f : j) files_.push_back(f.get<std::string>());
  } catch (const std::exception&) {
    files_.clear();  // first run or a damaged list: start afresh
  }
}

void RecentFiles::add(const std::string& p) {
  std::error_code ec;
  const std::string abs = fs::absolute(p, ec).string();
  files_.erase(std::remove(files_.begin(), files_.end(), abs), files_.end());
  files_.insert(files_.begin(), abs);
  if (files_.size() > 10) files_.resize(10);
  if (path_.empty()) return;
  try {
    fs::create_directories(fs::path(path_).parent_path());
    write_file_atomically(path_, nlohmann::json(files_).dump(2) + "\n");
  } catch (const std::exception&) {
    // A read-only home must not stop the viewer; the list simply is not kept.
  }
}

}  // namespace hwm::app
