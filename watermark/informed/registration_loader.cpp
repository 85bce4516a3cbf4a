// register_to_reference and resample_at_reference through the run-time module libhwm_registration.so
// (registration_module.h says why and where it is looked for).
#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "core/error.h"
#include "informed/registration.h"
#include "informed/registration_module.h"

namespace hwm {

namespace {

constexpr const char* kModuleName = "libhwm_registration.so";

std::vector<std::string> module_candidates() {
  std::vector<std::string> c;
  if (const char* env = std::getenv("HWM_REGISTRATION_MODULE"); env && *env) c.push_back(env);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    c.push_back((exe.parent_path() / kModuleName).string());
    c.push_back((exe.parent_path() / ".." / "lib" / "hwm" / kModuleName).string());
  }
#ifdef HWM_MODULE_DIR
  c.push_back(std::string(HWM_MODULE_DIR) + "/" + kModuleName);
#endif
  return c;
}

const RegistrationModule& module() {
  static std::mutex mutex;
  static const RegistrationModule* loaded = nullptr;
  std::lock_guard lock(mutex);
  if (loaded) return *loaded;
  std::string tried;
  for (const std::string& path : module_candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      tried += "\n  " + path + ": not there";
      continue;
    }
    void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      const char* e = dlerror();
      tried += "\n  " + path + ": " + (e ? e : "cannot be loaded");
      continue;
    }
    using Entry = const RegistrationModule* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(lib, "hwm_registration_module"));
    const RegistrationModule* m = entry ? entry() : nullptr;
    if (!m || m->abi != kRegistrationModuleAbi) {
      tried += "\n  " + path + ": not a matching hwm registration module (rebuild hwm)";
      continue;
    }
    loaded = m;
    return *loaded;
  }
  throw Error(std::string("the informed extraction needs ") + kModuleName +
              " (hwm's Open3D module, built with hwm), which was not found:" + tried +
              "\n  (set HWM_REGISTRATION_MODULE to its path)");
}

}  // namespace

Registration register_to_reference(const Mesh& suspect, const Mesh& reference, const RegistrationOptions& o,
                                   Progress& progress) {
  return module().register_to_reference(suspect, reference, o, progress);
}

Resampling resample_at_reference(const Mesh& aligned_suspect, const Mesh& reference, double bound) {
  return module().resample_at_reference(aligned_suspect, reference, bound);
}

void resample_turned(const Mesh& aligned_suspect, const Mesh& reference, double bound, const Vec3& center,
                     const Vec3& axis, const std::vector<double>& degrees,
                     const std::function<void(size_t, const Resampling&)>& each) {
  module().resample_turned(aligned_suspect, reference, bound, center, axis, degrees, each);
}

Mesh open3d_vertex_clustering(const Mesh& m, double cell) { return module().vertex_clustering(m, cell); }

Mesh open3d_quadric_decimation(const Mesh& m, int target_faces) { return module().quadric_decimation(m, target_faces); }

}  // namespace hwm
