#include "engine/osmesa_context.h"

#include <GL/osmesa.h>

#include <cstdlib>
#include <stdexcept>

#include "engine/renderer.h"

namespace hwm::engine {

namespace {
constexpr int kSize = 16;  // the default framebuffer is unused: renders go to FBOs
void* get_proc(const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); }
}  // namespace

OsmesaContext::OsmesaContext() {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx) throw std::runtime_error("OSMesa cannot create an OpenGL 3.3 core context");
  context_ = ctx;
  buffer_ = static_cast<unsigned char*>(std::calloc(kSize * kSize * 4, 1));
  make_current();
  load_gl(&get_proc);
}

OsmesaContext::~OsmesaContext() {
  if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
  std::free(buffer_);
}

void OsmesaContext::make_current() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_, GL_UNSIGNED_BYTE, kSize, kSize))
    throw std::runtime_error("OSMesa cannot make its context current");
}

}  // namespace hwm::engine
