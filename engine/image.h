// RGBA8 images: what screenshots and colour bars are made of, written to PNG atomically
// (temporary file then rename) through stb_image_write, read back through stb_image for golden tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hwm::engine {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // row-major, top row first
  Image() = default;
  Image(int w, int h, std::uint32_t fill = 0);
  std::uint8_t* at(int x, int y) { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
  const std::uint8_t* at(int x, int y) const { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
  // Source-over blend of `src` with its top-left corner at (x, y).
  void blend(const Image& src, int x, int y);
  void fill_rect(int x0, int y0, int x1, int y1, const std::uint8_t rgba[4]);
};

// Throws std::runtime_error naming the file.
void write_png(const Image& image, const std::string& path);
Image read_png(const std::string& path);

struct ImageDiff {
  int differing = 0;        // pixels with a channel beyond the tolerance
  int max_channel_diff = 0;
  Image diff;               // red where pixels differ, grey copy of the expected image elsewhere
};
ImageDiff compare_images(const Image& expected, const Image& actual, int tolerance);

// Text with stb_easy_font's vector glyphs, rasterised at `scale` (1 = about 7 pixels high).
void draw_text(Image& image, int x, int y, const std::string& text, const std::uint8_t rgba[4], int scale = 1);
int text_width(const std::string& text, int scale = 1);

}  // namespace hwm::engine
