// Headless OpenGL 3.3 core context through OSMesa (Mesa's llvmpipe on the CPU): no X server, no GLFW.
// Used by --batch and the golden-image tests; rendering goes to framebuffer objects of any size. libOSMesa
// is loaded with dlopen on the first context, so processes that never render do not pay for Mesa and LLVM.
#pragma once

#include <string>

namespace hwm::engine {

class OsmesaContext {
 public:
  OsmesaContext();  // creates, makes current and loads GL; throws std::runtime_error
  ~OsmesaContext();
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;
  void make_current();

 private:
  void* context_ = nullptr;
  unsigned char* buffer_ = nullptr;
};

}  // namespace hwm::engine
