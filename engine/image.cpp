#include "engine/image.h"

#include <stb_easy_font.h>
#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace hwm::engine {

Image::Image(int w, int h, std::uint32_t fill) : width(w), height(h), rgba(4 * static_cast<size_t>(w) * h) {
  for (size_t i = 0; i < rgba.size(); i += 4)
    for (int k = 0; k < 4; ++k) rgba[i + k] = static_cast<std::uint8_t>(fill >> (24 - 8 * k));
}

void Image::blend(const Image& src, int ox, int oy) {
  for (int y = 0; y < src.height; ++y) {
    const int ty = y + oy;
    if (ty < 0 || ty >= height) continue;
    for (int x = 0; x < src.width; ++x) {
      const int tx = x + ox;
      if (tx < 0 || tx >= width) continue;
      const std::uint8_t* s = src.at(x, y);
      std::uint8_t* d = at(tx, ty);
      const int a = s[3];
      for (int k = 0; k < 3; ++k) d[k] = static_cast<std::uint8_t>((s[k] * a + d[k] * (255 - a) + 127) / 255);
      d[3] = static_cast<std::uint8_t>(a + (d[3] * (255 - a) + 127) / 255);
    }
  }
}

void Image::fill_rect(int x0, int y0, int x1, int y1, const std::uint8_t c[4]) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, width), y1 = std::min(y1, height);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) std::copy(c, c + 4, at(x, y));
}

void write_png(const Image& image, const std::string& path) {
  std::vector<char> png;
  const auto sink = [](void* ctx, void* data, int size) {
    auto* out = static_cast<std::vector<char>*>(ctx);
    out->insert(out->end(), static_cast<char*>(data), static_cast<char*>(data) + size);
  };
  if (image.width <= 0 || image.height <= 0 ||
      !stbi_write_png_to_func(sink, &png, image.width, image.height, 4, image.rgba.data(), image.width * 4))
    throw std::runtime_error(path + ": cannot encode the PNG");
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(png.data(), static_cast<std::streamsize>(png.size()));
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      throw std::runtime_error(path + ": cannot write the PNG");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot move the PNG into place");
  }
}

Image read_png(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
  if (!data) throw std::runtime_error(path + ": cannot read the PNG (" + stbi_failure_reason() + ")");
  Image img;
  img.width = w, img.height = h;
  img.rgba.assign(data, data + 4 * static_cast<size_t>(w) * h);
  stbi_image_free(data);
  return img;
}

ImageDiff compare_images(const Image& e, const Image& a, int tolerance) {
  ImageDiff d;
  if (e.width != a.width || e.height != a.height) {
    d.differing = std::max(e.width * e.height, a.width * a.height);
    d.max_channel_diff = 255;
    d.diff = Image(std::max(1, a.width), std::max(1, a.height), 0xff0000ffu);
    return d;
  }
  d.diff = Image(e.width, e.height);
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      const std::uint8_t *p = e.at(x, y), *q = a.at(x, y);
      int m = 0;
      for (int k = 0; k < 4; ++k) m = std::max(m, std::abs(p[k] - q[k]));
      d.max_channel_diff = std::max(d.max_channel_diff, m);
      std::uint8_t* o = d.diff.at(x, y);
      if (m > tolerance) {
        ++d.differing;
        o[0] = 255, o[1] = 0, o[2] = 0, o[3] = 255;
      } else {
        const std::uint8_t g = static_cast<std::uint8_t>((p[0] + p[1] + p[2]) / 6 + 64);
        o[0] = o[1] = o[2] = g, o[3] = 255;
      }
    }
  return d;
}

void draw_text(Image& image, int x, int y, const std::string& text, const std::uint8_t c[4], int scale) {
  static thread_local std::vector<char> buffer(1 << 16);
  const int quads = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, buffer.data(),
                                        static_cast<int>(buffer.size()));
  // Each quad: 4 vertices of 16 bytes (x, y, z floats and a colour); glyph strokes are axis-aligned.
  for (int q = 0; q < quads; ++q) {
    const float* v = reinterpret_cast<const float*>(buffer.data() + 64 * q);
    const float x0 = v[0], y0 = v[1], x1 = v[8], y1 = v[9];
    image.fill_rect(x + static_cast<int>(x0 * scale), y + static_cast<int>(y0 * scale), x + static_cast<int>(x1 * scale),
                    y + static_cast<int>(y1 * scale), c);
  }
}

int text_width(const std::string& text, int scale) {
  return stb_easy_font_width(const_cast<char*>(text.c_str())) * scale;
}

}  // namespace hwm::engine
