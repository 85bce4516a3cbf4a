#include "engine/colorbar.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hwm::engine {

std::vector<double> nice_ticks(double lo, double hi, int count) {
  std::vector<double> t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(count - 1, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

Image make_colorbar(Colormap map, float lo, float hi, const std::string& title, int height, int scale,
                    const std::string& unit) {
  const std::uint8_t ink[4] = {20, 20, 20, 255};
  const std::uint8_t halo[4] = {255, 255, 255, 215};
  const int pad = 6 * scale, bar_w = 10 * scale, text_h = 8 * scale;
  const int title_scale = std::max(1, scale - 1);
  if (is_categorical(map)) {
    const char* labels[3] = {"valid", "invalid", "structure lost"};
    const float at[3] = {0.0f, kAuthInvalid / kAuthRange[1], 1.0f};
    const int w = pad * 2 + std::max(bar_w + 6 * scale + text_width(labels[2], scale), text_width(title, title_scale));
    Image img(w, pad * 2 + text_h * 6, 0);
    img.fill_rect(0, 0, img.width, img.height, halo);
    draw_text(img, pad, pad, title, ink, title_scale);
    for (int i = 0; i < 3; ++i) {
      const Rgb c = colormap_color(map, at[i]);
      const int y = pad + text_h * (i + 1) + 4 * scale * i + 2 * scale;
      const std::uint8_t border[4] = {60, 60, 60, 255}, fill[4] = {c[0], c[1], c[2], 255};
      img.fill_rect(pad - 1, y - 1, pad + bar_w + 1, y + text_h + 1, border);
      img.fill_rect(pad, y, pad + bar_w, y + text_h, fill);
      draw_text(img, pad + bar_w + 6 * scale, y + scale, labels[i], ink, scale);
    }
    return img;
  }
  char end_lo[48], end_hi[48];
  std::snprintf(end_hi, sizeof end_hi, "max %.4g", hi);
  std::snprintf(end_lo, sizeof end_lo, "min %.4g", lo);
  const std::vector<double> ticks = nice_ticks(lo, hi);
  std::vector<std::string> labels;
  int label_w = std::max(text_width(end_lo, scale), text_width(end_hi, scale));
  for (double t : ticks) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", t);
    labels.push_back(b);
    label_w = std::max(label_w, text_width(b, scale));
  }
  const int head = unit.empty() ? pad * 2 + text_h : pad * 2 + text_h + text_h * 3 / 2;
  const int w = std::max({pad * 2 + bar_w + 8 * scale + label_w, pad * 2 + text_width(title, title_scale),
                          pad * 2 + text_width(unit, title_scale)});
  Image img(w, height, 0);
  img.fill_rect(0, 0, img.width, img.height, halo);
  draw_text(img, pad, pad, title, ink, title_scale);
  if (!unit.empty()) {
    const std::uint8_t grey[4] = {70, 70, 70, 255};
    draw_text(img, pad, pad + text_h + text_h / 3, unit, grey, title_scale);
  }
  const int top = head + text_h, bottom = height - pad - text_h;
  const std::uint8_t border[4] = {60, 60, 60, 255};
  img.fill_rect(pad - 1, top - 1, pad + bar_w + 1, bottom + 1, border);
  for (int y = top; y < bottom; ++y) {
    const float t = 1.0f - static_cast<float>(y - top) / std::max(bottom - top - 1, 1);
    const Rgb c = colormap_color(map, t);
    const std::uint8_t px[4] = {c[0], c[1], c[2], 255};
    img.fill_rect(pad, y, pad + bar_w, y + 1, px);
  }
  // The exact ends, above and below the bar; the ticks between them, where they leave room.
  draw_text(img, pad, top - text_h - scale, end_hi, ink, scale);
  draw_text(img, pad, bottom + 2 * scale, end_lo, ink, scale);
  for (size_t i = 0; i < ticks.size(); ++i) {
    const double f = hi > lo ? (ticks[i] - lo) / (hi - lo) : 0.5;
    const int y = bottom - 1 - static_cast<int>(std::lround(f * (bottom - top - 1)));
    img.fill_rect(pad + bar_w, y, pad + bar_w + 4 * scale, y + std::max(1, scale / 2), ink);
    if (y - top < text_h || bottom - y < text_h) continue;  // the end labels say it
    draw_text(img, pad + bar_w + 6 * scale, y - 3 * scale, labels[i], ink, scale);
  }
  return img;
}

}  // namespace hwm::engine
