// OFF (and COFF): the header, vertices with optional colours, polygons; large triangle files parsed in
// pieces at once.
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


// The body of a large OFF file of triangles without colours, parsed in pieces at once: each piece
// of whole lines counts its records (lines with a token before any '#', as the sequential reader skips the
// others), the counts place every piece's first record, and each piece parses its vertices and triangles
// into their final slots. The result is the sequential reader's. Anything else (a polygon, a bad number, an
// index out of range, too few records) returns false, and the sequential reader then reads the file and
// reports the first problem with its line number.
bool read_off_body_parallel(std::string_view body, long long nv, long long nf, Mesh& m) {
  const size_t pieces = std::clamp<size_t>(body.size() >> 20, 1, 64);
  std::vector<size_t> cut(pieces + 1, body.size());
  cut[0] = 0;
  for (size_t p = 1; p < pieces; ++p) {
    const size_t at = std::max(cut[p - 1], body.size() / pieces * p);
    const size_t nl = body.find('\n', at);
    cut[p] = nl == std::string_view::npos ? body.size() : nl + 1;
  }
  auto for_lines = [&](size_t p, auto&& on_record) {
    size_t pos = cut[p];
    while (pos < cut[p + 1]) {
      size_t end = body.find('\n', pos);
      if (end == std::string_view::npos || end > cut[p + 1]) end = cut[p + 1];
      const std::string_view line = body.substr(pos, end - pos);
      pos = end + 1;
      size_t i = 0;
      while (i < line.size() && is_space(line[i])) ++i;
      if (i < line.size() && line[i] != '#' && !on_record(line)) return false;
    }
    return true;
  };
  std::vector<long long> first(pieces + 1, 0);
  tbb::parallel_for(size_t{0}, pieces, [&](size_t p) {
    long long n = 0;
    for_lines(p, [&](std::string_view) { return ++n, true; });
    first[p + 1] = n;
  });
  for (size_t p = 0; p < pieces; ++p) first[p + 1] += first[p];
  if (first[pieces] < nv + nf) return false;
  m.points.resize(static_cast<size_t>(nv));
  m.faces.resize(static_cast<size_t>(nf));
  std::vector<unsigned char> ok(pieces, 1);
  tbb::parallel_for(size_t{0}, pieces, [&](size_t p) {
    long long r = first[p];
    std::vector<std::string_view> tok;
    auto number = [](std::string_view s, auto& v) { return parse_all(s, v) == std::errc(); };
    ok[p] = for_lines(p, [&](std::string_view line) {
      const long long idx = r++;
      if (idx >= nv + nf) return true;  // after the last face: ignored, as the sequential reader does
      split(line, tok);
      if (idx < nv) {
        Vec3& q = m.points[static_cast<size_t>(idx)];
        return tok.size() >= 3 && number(tok[0], q.x) && number(tok[1], q.y) && number(tok[2], q.z);
      }
      long long n = 0;
      if (tok.size() < 4 || !number(tok[0], n) || n != 3) return false;
      Tri& t = m.faces[static_cast<size_t>(idx - nv)];
      for (int k = 0; k < 3; ++k) {
        long long v = 0;
        if (!number(tok[1 + k], v) || v < 0 || v >= nv) return false;
        t[k] = static_cast<int>(v);
      }
      return true;
    }) ? 1 : 0;
  });
  return std::all_of(ok.begin(), ok.end(), [](unsigned char x) { return x != 0; });
}

}  // namespace

Mesh read_off(std::string_view data, const std::string& path, const ReadOptions& opt) {
  Lines lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  // Header: "OFF" (or COFF/NOFF/...), counts possibly on the same line.
  auto next_tokens = [&]() {
    while (lines.next(line)) {
      split(line, tok);
      if (!tok.empty()) return true;
    }
    return false;
  };
  if (!next_tokens()) fail(path, "empty file");
  const std::string_view magic = tok[0];
  if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF") fail(path, "not an OFF file (no OFF header)");
  const bool has_color = magic.find('C') != std::string_view::npos;
  std::vector<std::string_view> counts(tok.begin() + 1, tok.end());
  if (counts.empty()) {
    if (!next_tokens()) fail(path, "truncated: no vertex and face counts after the OFF header");
    counts = tok;
  }
  if (counts.size() < 2) fail(path, "line " + std::to_string(lines.number()) + ": expected vertex and face counts");
  const long long nv = parse_int(counts[0], path, lines.number());
  const long long nf = parse_int(counts[1], path, lines.number());
  if (nv < 0 || nf < 0) fail(path, "line " + std::to_string(lines.number()) + ": negative vertex or face count");
  if (nv > (1LL << 31) - 1 || nf > (1LL << 31) - 1)
    fail(path, "the header announces " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                   " faces, more than hwm can index (2147483647)");
  if (opt.report) opt.report->format = "OFF";
  // "0 0 0" and "0" are the shortest vertex and face lines.
  check_counts_fit(6.0L * nv + 2.0L * nf, data.size() - std::min(data.size(), lines.position()),
                   std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces", path);
  check_vertex_limit(nv, opt, path);
  Mesh m;
  if (!has_color && nv + nf >= (1 << 16)) {
    if (read_off_body_parallel(data.substr(std::min(data.size(), lines.position())), nv, nf, m)) {
      if (opt.report) opt.report->face_sides[3] += nf;
      return m;
    }
    m = Mesh{};
  }
  m.points.reserve(nv);
  for (long long i = 0; i < nv; ++i) {
    if (!next_tokens())
      fail(path, "truncated: header announces " + std::to_string(nv) + " vertices, file ends after " +
                     std::to_string(i));
    if (tok.size() < 3) fail(path, "line " + std::to_string(lines.number()) + ": a vertex needs 3 coordinates");
    m.points.push_back({parse_double(tok[0], path, lines.number()), parse_double(tok[1], path, lines.number()),
                        parse_double(tok[2], path, lines.number())});
    if (has_color && tok.size() >= 6) {
      std::array<std::uint8_t, 3> c{};
      for (int k = 0; k < 3; ++k) {
        const double x = parse_double(tok[3 + k], path, lines.number());
        c[k] = to_channel(x <= 1.0 && tok[3 + k].find('.') != std::string_view::npos ? x * 255.0 + 0.5 : x);
      }
      m.colors.push_back(c);
    }
  }
  if (!m.colors.empty() && m.colors.size() != m.points.size()) m.colors.clear();
  m.faces.reserve(nf);
  std::vector<int> poly;
  for (long long i = 0; i < nf; ++i) {
    if (!next_tokens())
      fail(path, "truncated: header announces " + std::to_string(nf) + " faces, file ends after " + std::to_string(i));
    const long long n = parse_int(tok[0], path, lines.number());
    if (n < 0 || static_cast<long long>(tok.size()) < n + 1)
      fail(path, "line " + std::to_string(lines.number()) + ": face has fewer indices than its count " +
                     std::to_string(n));
    poly.clear();
    for (long long k = 0; k < n; ++k) {
      const long long idx = parse_int(tok[1 + k], path, lines.number());
      if (idx < 0 || idx >= nv)
        fail(path, "line " + std::to_string(lines.number()) + ": vertex index " + std::to_string(idx) +
                       " out of range (" + std::to_string(nv) + " vertices)");
      poly.push_back(static_cast<int>(idx));
    }
    add_polygon(m, poly, opt, path, lines.number());
  }
  return m;
}

}  // namespace hwm::io_detail
