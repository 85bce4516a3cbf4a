// The boundary between hwm_watermark and libhwm_registration.so, the run-time module that holds the
// Open3D code (registration.cpp). Open3D and what it pulls in (VTK, filament, Embree, assimp...) cost every
// process that links them about 90 ms of relocations and 40 MB of resident memory, so only the informed
// extraction loads them: registration_loader.cpp dlopens the module on the first call to
// register_to_reference or resample_at_reference and calls through this table.
//
// Where the module is looked for, in order: the file named by $HWM_REGISTRATION_MODULE; beside the running
// executable; ../lib/hwm/ from it; the build tree's lib/ folder (HWM_MODULE_DIR, set at compile time).
#pragma once

#include "informed/registration.h"

namespace hwm {

inline constexpr int kRegistrationModuleAbi = 7;  // raised whenever this table or the types it passes change

struct RegistrationModule {
  int abi;
  Registration (*register_to_reference)(const Mesh& suspect, const Mesh& reference, const RegistrationOptions& o,
                                        Progress& progress);
  Resampling (*resample_at_reference)(const Mesh& aligned_suspect, const Mesh& reference, double bound);
  void (*resample_turned)(const Mesh& aligned_suspect, const Mesh& reference, double bound, const Vec3& center,
                          const Vec3& axis, const std::vector<double>& degrees,
                          const std::function<void(size_t, const Resampling&)>& each);
  Mesh (*vertex_clustering)(const Mesh& m, double cell);
  Mesh (*quadric_decimation)(const Mesh& m, int target_faces);
};

// Inside the module: the Open3D implementations (registration.cpp) that the table points to, each behind a
// guard (registration_entry.cpp).
Registration register_to_reference_open3d(const Mesh& suspect, const Mesh& reference, const RegistrationOptions& o,
                                          Progress& progress);
Resampling resample_at_reference_open3d(const Mesh& aligned_suspect, const Mesh& reference, double bound);
void resample_turned_open3d(const Mesh& aligned_suspect, const Mesh& reference, double bound, const Vec3& center,
                            const Vec3& axis, const std::vector<double>& degrees,
                            const std::function<void(size_t, const Resampling&)>& each);
Mesh vertex_clustering_open3d(const Mesh& m, double cell);
Mesh quadric_decimation_open3d(const Mesh& m, int target_faces);

}  // namespace hwm

// The module's one exported symbol.
extern "C" const hwm::RegistrationModule* hwm_registration_module();
