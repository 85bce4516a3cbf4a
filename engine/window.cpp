#include "engine/window.h"

#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <stdexcept>

#include "engine/renderer.h"

namespace hwm::engine {

namespace {
std::string last_error;
void on_error(int, const char* description) { last_error = description; }
void* get_proc(const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }
}  // namespace

Window::Window(int width, int height, const std::string& title) {
  glfwSetErrorCallback(on_error);
  if (!glfwInit()) throw std::runtime_error("cannot open a window (" + last_error + ")");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, 4);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw std::runtime_error("cannot create an OpenGL 3.3 core window (" + last_error + ")");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
  load_gl(&get_proc);
}

Window::~Window() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::swap() { glfwSwapBuffers(window_); }
void Window::framebuffer_size(int& w, int& h) const { glfwGetFramebufferSize(window_, &w, &h); }

void Window::window_size(int& w, int& h) const { glfwGetWindowSize(window_, &w, &h); }
void Window::set_title(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

}  // namespace hwm::engine
