// Benchmark meshes: the shared semiregular bunny and midpoint subdivisions of it (about 16k, 65k, 260k
// and 1M vertices), normalised to the unit sphere, cached per process, and as files.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "attacks/subdivision.h"
#include "core/mesh_stats.h"
#include "io/mesh_io.h"

namespace hwm::bench {

inline const Mesh& shared_mesh(const std::string& rel) {
  static std::map<std::string, Mesh> cache;
  auto it = cache.find(rel);
  if (it == cache.end()) {
    Mesh m = read_mesh(std::string(HWM_SHARED_DIR) + "/meshes/" + rel);
    normalize_to_unit_sphere(m);
    it = cache.emplace(rel, std::move(m)).first;
  }
  return it->second;
}

// The 16k-vertex bunny subdivided `extra` times by Loop subdivision (smooth, so WCVs stay realistic).
inline const Mesh& bunny(int extra) {
  static std::map<int, Mesh> cache;
  auto it = cache.find(extra);
  if (it == cache.end()) {
    const Mesh& base = shared_mesh("semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off");
    it = cache.emplace(extra, subdivide(base, SubdivisionScheme::kLoop, extra)).first;
  }
  return it->second;
}

// bunny(extra) written once per process as an OFF in the temporary folder (shortest round-trip digits).
inline const std::string& bunny_file(int extra) {
  static std::map<int, std::string> cache;
  auto it = cache.find(extra);
  if (it == cache.end()) {
    const std::string p = (std::filesystem::temp_directory_path() / ("hwm_bench_bunny_" + std::to_string(extra) + ".off")).string();
    write_mesh(bunny(extra), p);
    it = cache.emplace(extra, p).first;
  }
  return it->second;
}

}  // namespace hwm::bench
