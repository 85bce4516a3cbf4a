// An ImGui file browser (open and save) with a mesh-extension filter, and the recent-files list kept in
// $XDG_CONFIG_HOME/hwm/recent.json (or ~/.config/hwm/recent.json).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hwm::app {

class FileBrowser {
 public:
  enum class Mode { kOpen, kSave };
  // `name`: the file name the field starts with (selected, so typing replaces it; Enter confirms it).
  // `hint`: a line under the field, the formats the extension chooses ("OBJ, OFF or PLY ...").
  void open(Mode mode, const std::string& title, const std::string& start_dir = "", const std::string& name = "",
            const std::string& hint = "");
  // Draws the modal when open; returns the chosen path once.
  std::optional<std::string> draw();
  bool is_open() const { return open_; }

 private:
  void refresh();
  bool open_ = false, just_opened_ = false;
  Mode mode_ = Mode::kOpen;
  std::string title_, hint_;
  std::filesystem::path dir_;
  std::vector<std::filesystem::directory_entry> entries_;
  char name_[512] = {};
  std::string error_;
  bool all_files_ = false;
};

class RecentFiles {
 public:
  RecentFiles();  // loads the list (missing or malformed: empty)
  void add(const std::string& path);  // most recent first, at most 10, saved atomically
  const std::vector<std::string>& list() const { return files_; }

 private:
  std::string path_;
  std::vector<std::string> files_;
};

bool is_mesh_file(const std::filesystem::path& p);

}  // namespace hwm::app
