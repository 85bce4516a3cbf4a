#include "core/digits.h"

#include <charconv>
#include <cstdio>
#include <cmath>

namespace hwm {

double round_to_digits(double x, int digits) {
  if (digits <= 0 || !std::isfinite(x)) return x;
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, digits);
  double y = 0;
  std::from_chars(buf, r.ptr, y);
  return y;
}

Vec3 round_to_digits(const Vec3& v, int digits) {
  return {round_to_digits(v.x, digits), round_to_digits(v.y, digits), round_to_digits(v.z, digits)};
}

std::string percent_text(double fraction, int significant) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g%%", significant, 100 * fraction);
  return b;
}

}  // namespace hwm
