// Storage precision: the final points are chosen on the grid of numbers the output file can represent (N
// significant digits, or every double when N = 0), so that each mark still reads correctly from the file:
// the rounded ideal position first, then the 27 grid points 1, 2, 4, ... up to 65,536 grid steps around it,
// nearest first.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "core/vec3.h"
#include "core/digits.h"

namespace hwm {

// x and its neighbours `k` grid steps away on either side.
inline std::array<double, 3> grid_neighbours(double x, int digits, double k) {
  if (digits <= 0) {
    const double ulp = std::nextafter(std::abs(x), INFINITY) - std::abs(x);
    return {x - k * ulp, x, x + k * ulp};
  }
  const double r = round_to_digits(x, digits);
  if (r == 0) return {0.0, 0.0, 0.0};
  const double step = std::pow(10.0, std::floor(std::log10(std::abs(r))) - digits + 1);
  return {round_to_digits(r - k * step, digits), r, round_to_digits(r + k * step, digits)};
}

// The grid point nearest to `ideal` that satisfies `keeps`, or nothing: first the rounded point, then the
// 27 points at 1, 2, 4, ... grid steps around it (up to 2^16 steps).
template <class Predicate>
std::optional<Vec3> snap_to_grid(const Vec3& ideal, int digits, Predicate keeps) {
  const Vec3 plain = digits > 0 ? round_to_digits(ideal, digits) : ideal;
  if (keeps(plain)) return plain;
  for (double k = 1; k <= 65536; k *= 2) {
    const auto gx = grid_neighbours(ideal.x, digits, k), gy = grid_neighbours(ideal.y, digits, k),
               gz = grid_neighbours(ideal.z, digits, k);
    std::array<std::pair<double, Vec3>, 27> c;
    int n = 0;
    for (double x : gx)
      for (double y : gy)
        for (double z : gz) {
          const Vec3 p{x, y, z};
          c[n++] = {norm2(p - ideal), p};
        }
    std::stable_sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [d, p] : c)
      if (keeps(p)) return p;
  }
  return std::nullopt;
}

}  // namespace hwm
