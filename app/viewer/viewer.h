// The desktop viewer (GLFW + Dear ImGui over engine/): load, tune, embed, attack, extract, verify and
// look at the distortion and authentication maps. Work runs on a JobRunner thread.
// --script FILE drives it from a JSON action list (GUI tests, demo screenshots), docs/viewer.md.
#pragma once

#include <string>

namespace hwm::app {

struct ViewerOptions {
  std::string file;           // mesh to open (default: the bundled asset)
  std::string script;         // JSON action list
  std::string script_report;  // where the script mode writes its frame and event report
  int width = 0, height = 0;  // --size WxH; 0: the last session's size (prefs.h), or 1500 x 950
  float ui_scale = 0;         // --ui-scale S; 0: the last session's, or 1
};

// Throws std::runtime_error when no window can be opened (no display).
int run_viewer(const ViewerOptions& options);

// The bundled default mesh: assets/bunny_semiregular.off beside the executable's source or install tree.
std::string default_mesh_path();

}  // namespace hwm::app
