#include "viewer/synthetic_input.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace hwm::app {

int key_code(const std::string& name) {
  if (name.size() == 1 && name[0] >= 'a' && name[0] <= 'z') return GLFW_KEY_A + (name[0] - 'a');
  if (name.size() == 1 && name[0] >= '0' && name[0] <= '9') return GLFW_KEY_0 + (name[0] - '0');
  static const struct {
    const char* name;
    int code;
  } kNamed[] = {{"enter", GLFW_KEY_ENTER}, {"escape", GLFW_KEY_ESCAPE}, {"tab", GLFW_KEY_TAB},
                {"space", GLFW_KEY_SPACE},  {"backspace", GLFW_KEY_BACKSPACE}, {"delete", GLFW_KEY_DELETE},
                {"home", GLFW_KEY_HOME},    {"end", GLFW_KEY_END}, {"left", GLFW_KEY_LEFT}, {"right", GLFW_KEY_RIGHT},
                {"up", GLFW_KEY_UP},        {"down", GLFW_KEY_DOWN}};
  for (const auto& k : kNamed)
    if (name == k.name) return k.code;
  if (name.size() >= 2 && name.size() <= 3 && name[0] == 'f' && name.find_first_not_of("0123456789", 1) == std::string::npos) {
    const int n = std::stoi(name.substr(1));
    if (n >= 1 && n <= 12) return GLFW_KEY_F1 + n - 1;
  }
  return -1;
}

void SyntheticInput::click(float x, float y, int button, bool shift, bool double_click) {
  Step move;
  move.move = true, move.pos = ImVec2(x, y), move.shift = shift;
  steps_.push_back(move);
  for (int i = 0; i < (double_click ? 2 : 1); ++i) {
    Step down = move, up = move;
    down.button = up.button = button;
    down.down = true;
    steps_.push_back(down);
    steps_.push_back(up);
  }
  Step after;  // the release is seen, the modifier let go
  after.move = true, after.pos = ImVec2(x, y);
  steps_.push_back(after);
}

void SyntheticInput::drag(float x0, float y0, float x1, float y1, int button, int steps) {
  Step s;
  s.move = true, s.pos = ImVec2(x0, y0);
  steps_.push_back(s);
  s.button = button, s.down = true;
  steps_.push_back(s);
  s.button = -1;
  for (int i = 1; i <= steps; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(steps);
    s.pos = ImVec2(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
    steps_.push_back(s);
  }
  s.button = button, s.down = false;
  steps_.push_back(s);
}

void SyntheticInput::type(const std::string& text) {
  Step s;
  s.chars = text;
  steps_.push_back(s);
}

void SyntheticInput::key(int glfw_key, bool ctrl, bool shift) {
  Step s;
  s.key = glfw_key, s.ctrl = ctrl, s.shift = shift;
  steps_.push_back(s);
  Step release;
  steps_.push_back(release);
}

void SyntheticInput::wheel(float x, float y, float turns) {
  Step s;
  s.move = true, s.pos = ImVec2(x, y);
  steps_.push_back(s);
  s.wheel = turns;
  steps_.push_back(s);
}

void SyntheticInput::apply(ImGuiIO& io) {
  if (!steps_.empty()) {
    active_ = true;
    const Step s = steps_.front();
    steps_.pop_front();
    if (s.move) pos_ = s.pos;
    if (s.button >= 0 && s.button < 3) buttons_[s.button] = s.down;
    ctrl_ = s.ctrl, shift_ = s.shift;
    if (held_key_ >= 0) io.KeysDown[held_key_] = false;
    held_key_ = -1;
    if (s.key >= 0 && s.key < IM_ARRAYSIZE(io.KeysDown)) io.KeysDown[held_key_ = s.key] = true;
    if (!s.chars.empty()) io.AddInputCharactersUTF8(s.chars.c_str());
    io.MouseWheel += s.wheel;
  }
  if (!active_) return;
  io.MousePos = pos_;
  for (int b = 0; b < 3; ++b) io.MouseDown[b] = buttons_[b];
  io.KeysDown[GLFW_KEY_LEFT_CONTROL] = ctrl_;
  io.KeysDown[GLFW_KEY_LEFT_SHIFT] = shift_;
  io.KeyCtrl = ctrl_;
  io.KeyShift = shift_;
}

}  // namespace hwm::app
