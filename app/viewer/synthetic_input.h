// Mouse and keyboard input that GUI scripts feed to the widgets: the same ImGuiIO fields the GLFW backend
// fills from the window system's events (cursor position, buttons, keys, modifiers, typed characters), set
// after the backend's frame and before ImGui's, one step a frame. So a script's click presses the real
// button, its typing edits the real field (with focus, selection, Enter and focus loss as a user's), and
// its key presses go through the viewer's shortcut handling, not around it.
#pragma once

#include <imgui.h>

#include <deque>
#include <string>

namespace hwm::app {

// The GLFW key code of a key's name in scripts ("a" to "z", "0" to "9", "enter", "escape", "tab", "space",
// "backspace", "delete", "home", "end", "left", "right", "up", "down", "f1" to "f12"); -1 when unknown.
int key_code(const std::string& name);

class SyntheticInput {
 public:
  // Moves to (x, y) in window pixels, presses and releases `button` (0 left, 1 right, 2 middle); twice for a
  // double click. `shift`: held throughout.
  void click(float x, float y, int button = 0, bool shift = false, bool double_click = false);
  // A drag from (x0, y0) to (x1, y1) with `button` held, in `steps` moves.
  void drag(float x0, float y0, float x1, float y1, int button, int steps);
  // Characters as typed (UTF-8).
  void type(const std::string& text);
  // `key` (a GLFW key code) pressed and released, with the modifiers held.
  void key(int glfw_key, bool ctrl = false, bool shift = false);
  // Wheel turns at (x, y).
  void wheel(float x, float y, float turns);
  // Steps not applied yet (a script waits for them before its next action).
  bool pending() const { return !steps_.empty(); }
  // Once any step was given, the cursor stays where the script put it (the window system's is ignored).
  void apply(ImGuiIO& io);

 private:
  struct Step {
    bool move = false;
    ImVec2 pos;
    int button = -1;
    bool down = false;
    std::string chars;
    int key = -1;
    bool ctrl = false, shift = false;
    float wheel = 0;
  };
  std::deque<Step> steps_;
  bool active_ = false;
  ImVec2 pos_{-1, -1};
  bool buttons_[3] = {false, false, false};
  bool ctrl_ = false, shift_ = false;
  int held_key_ = -1;
};

}  // namespace hwm::app
