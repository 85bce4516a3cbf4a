// STL, ASCII and binary: facets whose corners become shared vertices by exact position.
#include "io/mesh_read.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/file_names.h"
#include "io/number_text.h"
#include "io/gltf_io.h"

namespace hwm::io_detail {

namespace {

// ---- STL ----
// Facet corners become shared vertices by exact position (the first occurrence gives the index, -0 equals
// 0); a facet with two corners at one position has no area and is dropped (counted in the report).
class CornerMerger {
 public:
  int index(Mesh& m, const Vec3& p) {
    auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x == 0 ? 0.0 : x); };
    const Key k{bits(p.x), bits(p.y), bits(p.z)};
    const auto [it, added] = map_.try_emplace(k, m.num_vertices());
    if (added) m.points.push_back(p);
    return it->second;
  }

 private:
  using Key = std::array<std::uint64_t, 3>;
  struct Hash {
    size_t operator()(const Key& k) const {
      std::uint64_t h = 0x9e3779b97f4a7c15ULL;
      for (std::uint64_t v : k) h = (h ^ v) * 0xff51afd7ed558ccdULL, h ^= h >> 32;
      return static_cast<size_t>(h);
    }
  };
  std::unordered_map<Key, int, Hash> map_;
};

void add_facet(Mesh& m, CornerMerger& merger, const std::vector<Vec3>& corners, const ReadOptions& opt,
               const std::string& path, int line) {
  std::vector<int> poly;
  for (const Vec3& c : corners) poly.push_back(merger.index(m, c));
  if (opt.report) ++opt.report->stl_facets;
  std::vector<int> sorted = poly;
  std::sort(sorted.begin(), sorted.end());
  if (poly.size() >= 3 && std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    if (opt.report) ++opt.report->collapsed_facets;
    return;
  }
  add_polygon(m, poly, opt, path, line);
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return std::tolower(x) == std::tolower(y); });
}

bool starts_with_solid(std::string_view data) {
  size_t i = 0;
  while (i < data.size() && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  return data.size() - i >= 5 && iequals(data.substr(i, 5), "solid");
}

Mesh read_stl_binary(std::string_view data, const std::string& path, const ReadOptions& opt) {
  std::uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  check_vertex_limit(3LL * n, opt, path);
  if (opt.report) opt.report->format = "STL binary";
  Mesh m;
  CornerMerger merger;
  std::vector<Vec3> corners(3);
  for (std::uint32_t f = 0; f < n; ++f) {
    const char* rec = data.data() + 84 + 50ULL * f;
    for (int c = 0; c < 3; ++c) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 + 12 * c, 12);
      corners[c] = {xyz[0], xyz[1], xyz[2]};
    }
    add_facet(m, merger, corners, opt, path, static_cast<int>(f));
  }
  return m;
}

Mesh read_stl_ascii(std::string_view data, const std::string& path, const ReadOptions& opt) {
  if (opt.report) opt.report->format = "STL ascii";
  Lines lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  Mesh m;
  CornerMerger merger;
  std::vector<Vec3> corners;
  bool in_facet = false;
  auto where = [&]() { return "line " + std::to_string(lines.number()) + ": "; };
  while (lines.next(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    const std::string_view k = tok[0];
    if (iequals(k, "solid") || iequals(k, "endsolid") || iequals(k, "outer") || iequals(k, "endloop")) continue;
    if (iequals(k, "facet")) {
      if (in_facet) fail(path, where() + "'facet' inside a facet (missing 'endfacet')");
      in_facet = true;
      corners.clear();
    } else if (iequals(k, "vertex")) {
      if (!in_facet) fail(path, where() + "'vertex' outside a facet");
      if (tok.size() < 4) fail(path, where() + "a vertex needs 3 coordinates");
      if (static_cast<long long>(m.points.size()) >= opt.max_vertices)
        check_vertex_limit(static_cast<long long>(m.points.size()) + 1, opt, path);
      corners.push_back({parse_double(tok[1], path, lines.number()), parse_double(tok[2], path, lines.number()),
                         parse_double(tok[3], path, lines.number())});
    } else if (iequals(k, "endfacet")) {
      if (!in_facet) fail(path, where() + "'endfacet' without 'facet'");
      add_facet(m, merger, corners, opt, path, lines.number());
      in_facet = false;
    } else {
      fail(path, where() + "unexpected '" + std::string(k.substr(0, 40)) + "' in an ASCII STL file");
    }
  }
  if (in_facet) fail(path, "truncated: the last facet has no 'endfacet'");
  return m;
}

}  // namespace

// Binary when the size matches the facet count of the 84-byte header exactly (binary files may start with
// "solid" too), ASCII when the text starts with "solid", else binary if the announced facets fit.
Mesh read_stl(std::string_view data, const std::string& path, const ReadOptions& opt) {
  // ASCII STL never holds a NUL byte; binary files whose 80-byte header starts with "solid" usually do.
  const bool solid = starts_with_solid(data) && data.substr(0, 1024).find('\0') == std::string_view::npos;
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    const unsigned long long need = 84ULL + 50ULL * n;
    if (need == data.size() || (!solid && need <= data.size())) return read_stl_binary(data, path, opt);
    if (!solid)
      fail(path, "not an STL file: no 'solid' header, and the binary header announces " + std::to_string(n) +
                     " facets (" + std::to_string(need) + " bytes) in a file of " + std::to_string(data.size()));
  } else if (!solid) {
    fail(path, "not an STL file (too short for a binary STL, and no 'solid' header)");
  }
  return read_stl_ascii(data, path, opt);
}

}  // namespace hwm::io_detail
