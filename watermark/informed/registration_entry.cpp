// The module's entry (registration_module.h): the Open3D implementations of registration.cpp behind a table,
// each guarded so that Open3D's failures leave the module as hwm's own error, in plain words.
#include <string>

#include "core/error.h"
#include "informed/registration_module.h"

namespace hwm {

namespace {
// Open3D reports its failures as std::runtime_error with terminal colour codes ("[Open3D Error] (...)
// PointCloud::VoxelDownSample ... voxel_size is too small"): they leave the module as hwm's own error, in
// plain words, never as an abort.
std::string plain(const char* what) {
  std::string out;
  for (const char* c = what; *c; ++c) {
    if (*c == '\x1b') {  // ESC [ ... m
      while (*c && *c != 'm') ++c;
      if (!*c) break;
      continue;
    }
    out += *c;
  }
  return out;
}
template <class F>
auto guarded(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string(what) + " failed inside Open3D: " + plain(e.what()));
  }
}
Registration guarded_register(const Mesh& s, const Mesh& r, const RegistrationOptions& o, Progress& p) {
  return guarded("the registration", [&] { return register_to_reference_open3d(s, r, o, p); });
}
Resampling guarded_resample(const Mesh& s, const Mesh& r, double bound) {
  return guarded("the resampling", [&] { return resample_at_reference_open3d(s, r, bound); });
}
void guarded_turned(const Mesh& s, const Mesh& r, double bound, const Vec3& center, const Vec3& axis,
                    const std::vector<double>& degrees, const std::function<void(size_t, const Resampling&)>& each) {
  guarded("the resampling", [&] { resample_turned_open3d(s, r, bound, center, axis, degrees, each); });
}
Mesh guarded_clustering(const Mesh& m, double cell) {
  return guarded("the vertex clustering", [&] { return vertex_clustering_open3d(m, cell); });
}
Mesh guarded_quadric(const Mesh& m, int faces) {
  return guarded("the quadric decimation", [&] { return quadric_decimation_open3d(m, faces); });
}
}  // namespace

const RegistrationModule* registration_module() {
  static const RegistrationModule m{kRegistrationModuleAbi, &guarded_register, &guarded_resample,
                                    &guarded_turned, &guarded_clustering, &guarded_quadric};
  return &m;
}

}  // namespace hwm

extern "C" __attribute__((visibility("default"))) const hwm::RegistrationModule* hwm_registration_module() {
  return hwm::registration_module();
}
