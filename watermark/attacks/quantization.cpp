// Coordinate quantisation attacks: the paper's (distance to the centre on 2^b levels, Section VII-B) and the
// benchmark's (per-axis grid over the bounding box, Wang et al., SMI 2010).
#include <algorithm>
#include <cmath>

#include "attacks/attacks.h"

namespace hwm {

void quantize(Mesh& mesh, int bits, QuantizeMode mode) {
  const double levels = std::ldexp(1.0, bits) - 1;  // 2^b levels: indices 0 .. 2^b - 1
  if (mode == QuantizeMode::kBBox) {
    const BoundingBox bb = bounding_box(mesh.points);
    for (int k = 0; k < 3; ++k) {
      const double lo = bb.min[k], range = bb.max[k] - bb.min[k];
      if (!(range > 0)) continue;
      const double step = range / levels;
      for (Vec3& p : mesh.points) p[k] = lo + std::round((p[k] - lo) / step) * step;
    }
    return;
  }
  Vec3 c;
  for (const Vec3& p : mesh.points) c += p;
  c = c / static_cast<double>(mesh.points.size());
  double dmin = INFINITY, dmax = 0;
  for (const Vec3& p : mesh.points) {
    const double d = norm(p - c);
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
  }
  if (!(dmax > dmin)) return;
  const double step = (dmax - dmin) / levels;
  for (Vec3& p : mesh.points) {
    const Vec3 v = p - c;
    const double d = norm(v);
    if (d == 0) continue;
    const double q = dmin + std::round((d - dmin) / step) * step;
    p = c + v * (q / d);
  }
}

}  // namespace hwm
