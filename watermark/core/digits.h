// Decimal rounding exactly as the mesh writers print a coordinate (io/mesh_io.h, --precision N): what a point
// becomes once stored at N significant digits, for the embedders that keep their marks through that storage
// (schemes/precision_grid.h) and for the attack that simulates it; and the one percentage format of the
// library's messages.
#pragma once

#include <string>

#include "core/vec3.h"

namespace hwm {

// Rounds x to `digits` significant decimal digits exactly as the writers print it, so that a value passed
// through round_to_digits is written and read back unchanged. digits <= 0 returns x.
double round_to_digits(double x, int digits);
Vec3 round_to_digits(const Vec3& v, int digits);

// A fraction as a percentage at `significant` digits, printf's %g: percent_text(0.0148, 2) is "1.5%".
std::string percent_text(double fraction, int significant);

}  // namespace hwm
