#include "engine/colormap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hwm::engine {

namespace {

// Samples of matplotlib's viridis and plasma at t = 0, 0.1, ..., 1, and Moreland's cool-warm at
// t = 0, 0.25, 0.5, 0.75, 1; linear interpolation in between.
constexpr Rgb kViridis[] = {{68, 1, 84},    {72, 36, 117},  {65, 68, 135},  {53, 95, 141},  {42, 120, 142}, {33, 145, 140},
                            {34, 168, 132}, {68, 191, 112}, {122, 209, 81}, {189, 223, 38}, {253, 231, 37}};
constexpr Rgb kPlasma[] = {{13, 8, 135},   {65, 4, 157},   {106, 0, 168}, {143, 13, 164}, {177, 42, 144}, {204, 71, 120},
                           {225, 100, 98}, {242, 132, 75}, {252, 166, 54}, {252, 206, 37}, {240, 249, 33}};
constexpr Rgb kCoolWarm[] = {{59, 76, 192}, {141, 176, 254}, {221, 221, 221}, {244, 154, 123}, {180, 4, 38}};
// matplotlib's magma at t = 0, 0.1, ..., 1.
constexpr Rgb kMagma[] = {{0, 0, 4},      {22, 11, 57},   {59, 15, 112}, {95, 24, 127},  {131, 38, 129}, {168, 50, 125},
                          {205, 64, 113}, {236, 92, 96},  {250, 135, 97}, {254, 184, 129}, {252, 253, 191}};

// Turbo (Mikhailov 2019) by its published degree-5 polynomial fit, channel by channel.
Rgb turbo(float t) {
  const double x = std::clamp(std::isfinite(t) ? static_cast<double>(t) : 0.0, 0.0, 1.0);
  auto poly = [x](const double (&c)[6]) {
    return c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
  };
  static constexpr double kR[6] = {0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943};
  static constexpr double kG[6] = {0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604};
  static constexpr double kB[6] = {0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973};
  auto byte = [](double v) { return static_cast<std::uint8_t>(std::lround(255 * std::clamp(v, 0.0, 1.0))); };
  return {byte(poly(kR)), byte(poly(kG)), byte(poly(kB))};
}

template <size_t N>
Rgb lerp_table(const Rgb (&table)[N], float t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0f, 0.0f, 1.0f);
  const float x = t * (N - 1);
  const size_t i = std::min(static_cast<size_t>(x), N - 2);
  const float f = x - static_cast<float>(i);
  Rgb r;
  for (int k = 0; k < 3; ++k) r[k] = static_cast<std::uint8_t>(std::lround(table[i][k] * (1 - f) + table[i + 1][k] * f));
  return r;
}

}  // namespace

Colormap colormap_from_name(const std::string& n) {
  if (n == "viridis") return Colormap::kViridis;
  if (n == "plasma") return Colormap::kPlasma;
  if (n == "magma") return Colormap::kMagma;
  if (n == "turbo") return Colormap::kTurbo;
  if (n == "coolwarm" || n == "diverging") return Colormap::kCoolWarm;
  if (n == "authentication" || n == "auth") return Colormap::kAuthentication;
  throw std::invalid_argument("unknown colormap '" + n + "' (viridis, plasma, magma, turbo, coolwarm, authentication)");
}

const char* colormap_name(Colormap c) {
  switch (c) {
    case Colormap::kViridis: return "viridis";
    case Colormap::kPlasma: return "plasma";
    case Colormap::kMagma: return "magma";
    case Colormap::kTurbo: return "turbo";
    case Colormap::kCoolWarm: return "coolwarm";
    case Colormap::kAuthentication: return "authentication";
  }
  return "?";
}

bool is_categorical(Colormap c) { return c == Colormap::kAuthentication; }

Rgb colormap_color(Colormap c, float t) {
  switch (c) {
    case Colormap::kViridis: return lerp_table(kViridis, t);
    case Colormap::kPlasma: return lerp_table(kPlasma, t);
    case Colormap::kMagma: return lerp_table(kMagma, t);
    case Colormap::kTurbo: return turbo(t);
    case Colormap::kCoolWarm: return lerp_table(kCoolWarm, t);
    case Colormap::kAuthentication:
      return t < 1.0f / 3 ? Rgb{255, 255, 255} : (t < 5.0f / 6 ? Rgb{230, 20, 20} : Rgb{60, 90, 220});
  }
  return {0, 0, 0};
}

std::vector<std::uint8_t> colormap_texels(Colormap c) {
  std::vector<std::uint8_t> t(256 * 4);
  for (int i = 0; i < 256; ++i) {
    const Rgb rgb = colormap_color(c, i / 255.0f);
    t[4 * i] = rgb[0], t[4 * i + 1] = rgb[1], t[4 * i + 2] = rgb[2], t[4 * i + 3] = 255;
  }
  return t;
}

std::array<float, 2> ScalarRange::resolve(const std::vector<float>& v) const {
  if (mode == Mode::kFixed) return {lo, hi};
  float mn = INFINITY, mx = -INFINITY;
  for (float x : v)
    if (std::isfinite(x)) mn = std::min(mn, x), mx = std::max(mx, x);
  if (!(mn <= mx)) return {0, 1};
  if (mode == Mode::kSymmetric) {
    const float m = std::max(std::abs(mn), std::abs(mx));
    return {-m, m > 0 ? m : 1};
  }
  if (mn == mx) return {mn, mn + 1};
  return {mn, mx};
}

}  // namespace hwm::engine
