// Colormaps for per-vertex scalars (the perceptual viridis, plasma and magma, turbo, a diverging cool-warm)
// and the categorical authentication map of Fig. 12 (valid white, invalid red, structure lost blue), with
// auto, fixed and symmetric ranges.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hwm::engine {

// Scripts, jobs and files name them (colormap_from_name); the order is not part of any format.
enum class Colormap { kViridis, kPlasma, kCoolWarm, kAuthentication, kMagma, kTurbo };
Colormap colormap_from_name(const std::string& name);  // throws std::invalid_argument
const char* colormap_name(Colormap c);
bool is_categorical(Colormap c);

using Rgb = std::array<std::uint8_t, 3>;
// The authentication map's per-vertex values and the range to draw them with. Invalid sits between valid and
// structure lost so that across a valid-invalid face the colour changes half-way, as for two classes.
inline constexpr float kAuthValid = 0, kAuthInvalid = 1, kAuthLost = 1.5f;
inline constexpr std::array<float, 2> kAuthRange = {0, 1.5f};
// t in [0, 1]; for the authentication map (over kAuthRange) t < 1/3 is valid (white), t < 5/6 invalid (red),
// and above structure lost (blue).
Rgb colormap_color(Colormap c, float t);
// 256 texels for the colormap texture.
std::vector<std::uint8_t> colormap_texels(Colormap c);

struct ScalarRange {
  enum class Mode { kAuto, kFixed, kSymmetric };
  Mode mode = Mode::kAuto;
  float lo = 0, hi = 1;  // for kFixed
  // The range to draw these values with: auto = [min, max]; symmetric = [-m, m] with m = max |v|.
  std::array<float, 2> resolve(const std::vector<float>& values) const;
};

}  // namespace hwm::engine
