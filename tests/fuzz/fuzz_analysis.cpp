// libFuzzer target: validation, the diagnosis of `hwm info` and the semiregular analysis of arbitrary small
// meshes: random connectivity, degenerate and duplicate faces, NaN, infinite, huge and tiny coordinates
// (docs/reliability.md).
#include <cmath>
#include <cstring>
#include <limits>

#include "core/mesh_diagnosis.h"
#include "wavelet/level_stats.h"
#include "fuzz_common.h"
#include "wavelet/lazy_wavelet.h"

namespace {

class Bytes {
 public:
  Bytes(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  bool empty() const { return i_ >= n_; }
  uint8_t byte() { return i_ < n_ ? d_[i_++] : 0; }
  double coordinate() {
    switch (byte() % 8) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return std::numeric_limits<double>::infinity();
      case 2: return 1e300 * (byte() - 128);
      case 3: return 1e-300 * byte();
      case 4: {
        double v = 0;
        uint8_t b[8];
        for (uint8_t& x : b) x = byte();
        std::memcpy(&v, b, 8);
        return v;
      }
      default: return (static_cast<int>(byte()) - 128) / 16.0;
    }
  }

 private:
  const uint8_t* d_;
  size_t n_, i_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  hwm::Mesh m;
  const int nv = in.byte() % 48 + 1;
  const int nf = in.byte() % 96;
  for (int v = 0; v < nv; ++v) m.points.push_back({in.coordinate(), in.coordinate(), in.coordinate()});
  for (int f = 0; f < nf && !in.empty(); ++f)
    m.faces.push_back({in.byte() % (nv + 1), in.byte() % (nv + 1), in.byte() % (nv + 1)});  // nv: out of range
  const hwm::MeshDiagnosis d = hwm::diagnose_mesh(m);
  (void)d.problems();
  try {
    hwm::validate_mesh(m, "fuzz");
    hwm::AnalysisOptions ao;
    const hwm::Hierarchy h = hwm::analyze(m, ao);
    (void)hwm::mesh_stats(m, h);
  } catch (const hwm::Error&) {
  }
  return 0;
}
