// libFuzzer target: blind extraction of the three marks from random points over a valid semiregular
// connectivity (the icosahedron subdivided three times, tests/fuzz/ico_connectivity.h), with the smoothing
// hypotheses on, and the fragile authentication of any mesh (docs/reliability.md).
#include <cstring>

#include "fuzz_common.h"
#include "keys/keys.h"
#include "schemes/hierarchical.h"
#include "wavelet/lazy_wavelet.h"

namespace {

const hwm::Mesh& base() {
  static const hwm::Mesh m = hwm::read_mesh(HWM_FUZZ_FIXTURE);
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hwm::Mesh m = base();
  // Each input byte pair moves one coordinate: small moves, huge ones, NaN.
  for (size_t i = 0; i + 1 < size; i += 2) {
    const size_t k = (static_cast<size_t>(data[i]) * 131 + i) % (3 * m.points.size());
    double& c = k % 3 == 0 ? m.points[k / 3].x : k % 3 == 1 ? m.points[k / 3].y : m.points[k / 3].z;
    const int8_t b = static_cast<int8_t>(data[i + 1]);
    if (b == -128) c = std::numeric_limits<double>::quiet_NaN();
    else if (b == 127) c *= 1e200;
    else c += b / 256.0;
  }
  static const hwm::Keys keys = hwm::Keys::from_passphrase("fuzz");
  hwm::WatermarkParams params;
  params.robust.unsmooth = 4;  // a few hypotheses, so one input stays fast
  try {
    hwm::validate_mesh(m, "fuzz");
    const hwm::Hierarchy h = hwm::analyze(m, hwm::analysis_options(params));
    (void)hwm::extract_watermarks(h, keys, params, 16);
  } catch (const hwm::Error&) {
  }
  try {
    (void)hwm::authenticate_fragile(m, "fuzz", keys, params);
  } catch (const hwm::Error&) {
  }
  return 0;
}
