#include "viewer/prefs.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <filesystem>
#include <cstdlib>

#include "core/error.h"
#include "io/atomic_file.h"

namespace hwm::app {

std::string viewer_prefs_path() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  if (xdg && *xdg) return std::string(xdg) + "/hwm/viewer.json";
  if (home && *home) return std::string(home) + "/.config/hwm/viewer.json";
  return "";
}

std::optional<ViewerPrefs> read_viewer_prefs(const std::string& path) {
  try {
    const auto j = nlohmann::json::parse(read_file(path));
    ViewerPrefs p;
    p.width = j.at("width").get<int>();
    p.height = j.at("height").get<int>();
    p.ui_scale = j.value("ui_scale", 1.0f);
    if (p.width < 320 || p.width > 16384 || p.height < 320 || p.height > 16384 || !(p.ui_scale >= 0.75f && p.ui_scale <= 2.5f))
      return std::nullopt;
    return p;
  } catch (const std::exception&) {
    return std::nullopt;  // first run, or a damaged file: the defaults
  }
}

void write_viewer_prefs(const std::string& path, const ViewerPrefs& p) {
  const nlohmann::json j = {{"width", p.width}, {"height", p.height}, {"ui_scale", p.ui_scale}};
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  write_file_atomically(path, j.dump(2) + "\n");
}

std::pair<int, int> parse_window_size(const std::string& text, const std::string& option) {
  const size_t x = text.find('x');
  int w = 0, h = 0;
  const bool ok = x != std::string::npos &&
                  std::from_chars(text.data(), text.data() + x, w).ptr == text.data() + x &&
                  std::from_chars(text.data() + x + 1, text.data() + text.size(), h).ptr == text.data() + text.size();
  if (!ok || w < 320 || w > 16384 || h < 320 || h > 16384)
    throw InvalidParameter(option + " must be WIDTHxHEIGHT, each from 320 to 16384 pixels (e.g. 1280x800), not \"" + text + "\"");
  return {w, h};
}

}  // namespace hwm::app
