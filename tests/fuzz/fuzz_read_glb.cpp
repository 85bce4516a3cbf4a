// libFuzzer target: the glTF binary reader (tinygltf, libdraco and hwm's accessors; docs/reliability.md),
// and writing the file back with moved points (the JSON patch, in memory: nothing is written to disk).
#include <span>

#include "fuzz_common.h"
#include "io/gltf_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes = hwm::fuzz::as_view(data, size);
  hwm::fuzz::read_both_ways(bytes, "fuzz.glb");
  hwm::ReadOptions o;
  o.validate = false;
  o.max_vertices = 100000;
  hwm::FileCapture capture;
  std::vector<int> map;
  o.capture = &capture;
  o.weld_map = &map;
  try {
    const hwm::Mesh m = hwm::parse_mesh(bytes, "fuzz.glb", o);
    std::vector<hwm::Vec3> points(map.size());
    for (size_t i = 0; i < map.size(); ++i) points[i] = m.points[map[i]] * 1.001;
    if (capture.gltf) hwm::format_gltf(*capture.gltf, points, "fuzz_out.glb");
  } catch (const hwm::Error&) {
  }
  return 0;
}
