// A GLFW window with an OpenGL 3.3 core context (the viewer). Input callbacks stay with the caller
// (the app installs ImGui's); the engine only creates, presents and reports the framebuffer size.
#pragma once

#include <string>

struct GLFWwindow;

namespace hwm::engine {

class Window {
 public:
  // Throws std::runtime_error when there is no display or no OpenGL 3.3.
  Window(int width, int height, const std::string& title);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  GLFWwindow* handle() const { return window_; }
  bool should_close() const;
  void swap();
  void framebuffer_size(int& w, int& h) const;
  void window_size(int& w, int& h) const;  // in screen coordinates (what --size sets)
  void set_title(const std::string& title);

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace hwm::engine
