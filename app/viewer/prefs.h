// What the viewer remembers between sessions: the window size and the UI scale, in
// $XDG_CONFIG_HOME/hwm/viewer.json (or ~/.config/hwm/viewer.json). --size WxH and --ui-scale S win over it.
#pragma once

#include <optional>
#include <string>

namespace hwm::app {

struct ViewerPrefs {
  int width = 1500, height = 950;
  float ui_scale = 1;
};

// Empty when neither XDG_CONFIG_HOME nor HOME is set.
std::string viewer_prefs_path();
// Nothing when the file is missing or damaged, or holds sizes outside 320..16384 or a scale outside 0.75..2.5.
std::optional<ViewerPrefs> read_viewer_prefs(const std::string& path);
// Atomic; throws Error naming the file.
void write_viewer_prefs(const std::string& path, const ViewerPrefs& p);

// "WxH" (e.g. 1280x800, each from 320 to 16384); throws InvalidParameter naming `option` otherwise.
std::pair<int, int> parse_window_size(const std::string& text, const std::string& option);

}  // namespace hwm::app
