#include "engine/osmesa_context.h"

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "engine/renderer.h"

namespace hwm::engine {

namespace {
constexpr int kSize = 16;  // the default framebuffer is unused: renders go to FBOs

// OSMesa (with Mesa's LLVM) is loaded on first use rather than linked: linked, it costs every hwm process
// about 70 ms of relocations and 50 MB of resident memory, also the commands that never render.
struct OsmesaApi {
  decltype(&::OSMesaCreateContextAttribs) create = nullptr;
  decltype(&::OSMesaDestroyContext) destroy = nullptr;
  decltype(&::OSMesaMakeCurrent) make_current = nullptr;
  decltype(&::OSMesaGetProcAddress) get_proc_address = nullptr;
  std::string error;
};

const OsmesaApi& osmesa() {
  static const OsmesaApi api = [] {
    OsmesaApi a;
    void* lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
    if (!lib) lib = dlopen("libOSMesa.so", RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      const char* e = dlerror();
      a.error = std::string("cannot load OSMesa (Debian package libosmesa6) for headless rendering: ") + (e ? e : "?");
      return a;
    }
    a.create = reinterpret_cast<decltype(a.create)>(dlsym(lib, "OSMesaCreateContextAttribs"));
    a.destroy = reinterpret_cast<decltype(a.destroy)>(dlsym(lib, "OSMesaDestroyContext"));
    a.make_current = reinterpret_cast<decltype(a.make_current)>(dlsym(lib, "OSMesaMakeCurrent"));
    a.get_proc_address = reinterpret_cast<decltype(a.get_proc_address)>(dlsym(lib, "OSMesaGetProcAddress"));
    if (!a.create || !a.destroy || !a.make_current || !a.get_proc_address)
      a.error = "the OSMesa library lacks OSMesaCreateContextAttribs (Mesa 12 or later is needed)";
    return a;
  }();
  if (!api.error.empty()) throw std::runtime_error(api.error);
  return api;
}

void* get_proc(const char* name) { return reinterpret_cast<void*>(osmesa().get_proc_address(name)); }
}  // namespace

OsmesaContext::OsmesaContext() {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext ctx = osmesa().create(attribs, nullptr);
  if (!ctx) throw std::runtime_error("OSMesa cannot create an OpenGL 3.3 core context");
  context_ = ctx;
  buffer_ = static_cast<unsigned char*>(std::calloc(kSize * kSize * 4, 1));
  make_current();
  load_gl(&get_proc);
}

OsmesaContext::~OsmesaContext() {
  if (context_) osmesa().destroy(static_cast<OSMesaContext>(context_));
  std::free(buffer_);
}

void OsmesaContext::make_current() {
  if (!osmesa().make_current(static_cast<OSMesaContext>(context_), buffer_, GL_UNSIGNED_BYTE, kSize, kSize))
    throw std::runtime_error("OSMesa cannot make its context current");
}

}  // namespace hwm::engine
