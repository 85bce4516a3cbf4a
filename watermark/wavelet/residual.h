// The residuals that make the lazy wavelet exactly invertible (wavelet/lazy_wavelet.h): an odd point is its
// edge's midpoint plus the WCV plus a residual, the difference the floating-point sum loses, signed zeros
// included, so that synthesis gives the input's bits back. Shared by the analysis and the synthesis.
#pragma once

#include <cmath>

#include "core/vec3.h"

namespace hwm::wavelet_detail {

// w + r, except that a +0.0 residual keeps w as it is (even -0.0) and a -0.0 residual flips the sign of
// a zero w (a signed zero that addition cannot produce).
inline double add_residual(double w, double r) {
  if (r != 0) return w + r;
  return std::signbit(r) && w == 0 ? -w : w;
}
inline double residual_of(double v, double w) {
  if (v == 0 && w == 0 && std::signbit(v) != std::signbit(w)) return -0.0;
  return v == w ? 0.0 : v - w;
}
inline Vec3 add_residual(const Vec3& w, const Vec3& r) {
  return {add_residual(w.x, r.x), add_residual(w.y, r.y), add_residual(w.z, r.z)};
}

}  // namespace hwm::wavelet_detail
