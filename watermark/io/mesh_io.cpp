#include "io/mesh_io.h"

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

namespace hwm {

namespace {

// Line-oriented tokenizer over an in-memory file with line numbers for error messages.
class Lines {
 public:
  explicit Lines(std::string_view data) : data_(data) {}
  bool next(std::string_view& line) {
    while (pos_ < data_.size()) {
      size_t end = data_.find('\n', pos_);
      if (end == std::string_view::npos) end = data_.size();
      line = data_.substr(pos_, end - pos_);
      pos_ = end + 1;
      ++number_;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      return true;
    }
    return false;
  }
  int number() const { return number_; }
  size_t position() const { return pos_; }

 private:
  std::string_view data_;
  size_t pos_ = 0;
  int number_ = 0;
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Splits on whitespace, stopping at a '#' comment.
void split(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i >= line.size() || line[i] == '#') break;
    size_t j = i;
    while (j < line.size() && !is_space(line[j])) ++j;
    tokens.push_back(line.substr(i, j - i));
    i = j;
  }
}

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw MeshError(path + ": " + what); }

// A colour channel in 0..255 from a file's value (NaN, found by fuzzing, becomes 0 instead of an undefined cast).
std::uint8_t to_channel(double x) { return std::isfinite(x) ? static_cast<std::uint8_t>(std::clamp(x, 0.0, 255.0)) : 0; }

// from_chars over the whole of `s` (a double may start with '+', as some writers put it); an error also when
// anything follows the number.
std::errc parse_all(std::string_view s, double& v) {
  const char* b = s.data();
  if (!s.empty() && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
  return ec != std::errc() ? ec : p != s.data() + s.size() ? std::errc::invalid_argument : std::errc();
}
std::errc parse_all(std::string_view s, long long& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec != std::errc() ? ec : p != s.data() + s.size() ? std::errc::invalid_argument : std::errc();
}

double parse_double(std::string_view s, const std::string& path, int line) {
  double v = 0;
  const std::errc ec = parse_all(s, v);
  if (ec == std::errc::result_out_of_range) return v;  // denormal or overflow: let validation judge
  if (ec != std::errc()) {
    // from_chars does not take "nan"/"inf" spellings with signs in every libstdc++; accept them explicitly.
    std::string t(s);
    std::transform(t.begin(), t.end(), t.begin(), ::tolower);
    if (t == "nan" || t == "-nan" || t == "+nan") return std::numeric_limits<double>::quiet_NaN();
    if (t == "inf" || t == "+inf" || t == "infinity") return std::numeric_limits<double>::infinity();
    if (t == "-inf" || t == "-infinity") return -std::numeric_limits<double>::infinity();
    fail(path, "line " + std::to_string(line) + ": '" + std::string(s) + "' is not a number");
  }
  return v;
}

long long parse_int(std::string_view s, const std::string& path, int line) {
  long long v = 0;
  if (parse_all(s, v) != std::errc())
    fail(path, "line " + std::to_string(line) + ": '" + std::string(s) + "' is not an integer");
  return v;
}

void add_polygon(Mesh& m, const std::vector<int>& poly, const ReadOptions& opt, const std::string& path,
                 int line) {
  if (opt.report) ++opt.report->face_sides[static_cast<int>(poly.size())];
  if (poly.size() < 3) {
    if (opt.lenient) {
      if (opt.report) ++opt.report->short_faces;
      return;
    }
    fail(path, "line " + std::to_string(line) + ": a face needs at least 3 vertices");
  }
  if (poly.size() > 3 && !opt.triangulate)
    fail(path, "line " + std::to_string(line) + ": face with " + std::to_string(poly.size()) +
                   " sides; hwm needs triangles (use --triangulate to fan-triangulate polygons)");
  for (size_t i = 1; i + 1 < poly.size(); ++i) m.faces.push_back({poly[0], poly[i], poly[i + 1]});
}

void note_extra(FileCapture& c, const std::string& what) {
  if (std::find(c.extras.begin(), c.extras.end(), what) == c.extras.end()) c.extras.push_back(what);
}

void check_vertex_limit(long long nv, const ReadOptions& opt, const std::string& path) {
  if (nv > opt.max_vertices)
    fail(path, std::to_string(nv) + " vertices is over the limit of " + std::to_string(opt.max_vertices) +
                   " (raise it with --max-vertices if the file is genuine)");
}

// A header's counts must fit in the bytes that follow it: `needed` is the least number of bytes the
// announced entries take, so a forged count is refused before anything is allocated.
void check_counts_fit(long double needed, size_t available, const std::string& what, const std::string& path) {
  if (needed > static_cast<long double>(available) + 1)
    fail(path, "the header announces " + what + ", which needs at least " +
                   std::to_string(static_cast<unsigned long long>(std::min<long double>(needed, 1e19L))) +
                   " bytes, but only " + std::to_string(available) + " follow it (truncated or forged header)");
}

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

Mesh read_obj(std::string_view data, const std::string& path, const ReadOptions& opt) {
  Lines lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  Mesh m;
  std::vector<int> poly;
  struct PendingFace { std::vector<long long> idx; int line; };
  std::vector<long long> raw;
  bool any_vertex_line = false;
  while (lines.next(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    if (tok[0] == "v") {
      any_vertex_line = true;
      if (static_cast<long long>(m.points.size()) >= opt.max_vertices)
        check_vertex_limit(static_cast<long long>(m.points.size()) + 1, opt, path);
      if (tok.size() < 4) fail(path, "line " + std::to_string(lines.number()) + ": a vertex needs 3 coordinates");
      m.points.push_back({parse_double(tok[1], path, lines.number()), parse_double(tok[2], path, lines.number()),
                          parse_double(tok[3], path, lines.number())});
      if (opt.capture) {
        const size_t from = static_cast<size_t>(tok[1].data() - data.data());
        const size_t to = static_cast<size_t>(tok[3].data() + tok[3].size() - data.data());
        opt.capture->text_spans.push_back({from, to - from, m.num_vertices() - 1, -1});
        if (tok.size() > 4) note_extra(*opt.capture, tok.size() >= 7 ? "vertex colours" : "vertex weights");
      }
    } else if (tok[0] == "f") {
      poly.clear();
      std::vector<std::array<int, 3>> corners;
      for (size_t k = 1; k < tok.size(); ++k) {
        std::string_view t = tok[k];
        const size_t slash = t.find('/');
        std::string_view rest = slash != std::string_view::npos ? t.substr(slash + 1) : std::string_view();
        if (slash != std::string_view::npos) t = t.substr(0, slash);
        long long idx = parse_int(t, path, lines.number());
        const long long nv = static_cast<long long>(m.points.size());
        if (idx < 0) idx = nv + idx + 1;  // relative index
        if (idx < 1 || idx > nv)
          fail(path, "line " + std::to_string(lines.number()) + ": vertex index " + std::string(tok[k]) +
                         " out of range (" + std::to_string(nv) + " vertices so far)");
        poly.push_back(static_cast<int>(idx - 1));
        if (opt.capture) {  // v/vt/vn: the texture coordinate's and the normal's indices, when valid
          const auto index_of = [&](std::string_view part, size_t count) {
            long long i = 0;
            if (part.empty() || parse_all(part, i) != std::errc()) return -1;
            if (i < 0) i = static_cast<long long>(count) + i + 1;
            return i >= 1 && i <= static_cast<long long>(count) ? static_cast<int>(i - 1) : -1;
          };
          const size_t s2 = rest.find('/');
          const int vt = index_of(rest.substr(0, s2), opt.capture->obj_uvs.size());
          const int vn = s2 != std::string_view::npos ? index_of(rest.substr(s2 + 1), opt.capture->obj_normals.size()) : -1;
          corners.push_back({static_cast<int>(idx - 1), vt, vn});
        }
      }
      const size_t before = m.faces.size();
      add_polygon(m, poly, opt, path, lines.number());
      if (opt.capture)  // the corners of the triangles add_polygon made: a fan from the first corner
        for (size_t i = 1; i + 1 < corners.size() && before + i - 1 < m.faces.size(); ++i)
          opt.capture->obj_corners.insert(opt.capture->obj_corners.end(), {corners[0], corners[i], corners[i + 1]});
    } else if (opt.capture && (tok[0] == "vt" || tok[0] == "vn")) {
      std::array<double, 3> v{0, 0, 0};
      for (size_t k = 1; k < tok.size() && k <= 3; ++k) v[k - 1] = parse_double(tok[k], path, lines.number());
      (tok[0] == "vt" ? opt.capture->obj_uvs : opt.capture->obj_normals).push_back(v);
    } else if (opt.capture && tok[0] == "mtllib") {
      opt.capture->obj_material_lines.emplace_back(line);
    } else if (opt.capture && tok[0] == "usemtl" &&
               std::none_of(opt.capture->obj_material_lines.begin(), opt.capture->obj_material_lines.end(),
                            [](const std::string& l) { return l.rfind("usemtl", 0) == 0; })) {
      opt.capture->obj_material_lines.emplace_back(line);
    } else if ((tok[0] == "l" || tok[0] == "p") && opt.report) {
      ++opt.report->ignored_elements;
    }
    if (opt.capture && tok[0] != "v" && tok[0] != "f" && tok[0][0] != '#') note_extra(*opt.capture, "'" + std::string(tok[0]) + "' lines");
  }
  if (opt.report) opt.report->format = "OBJ";
  if (!any_vertex_line && m.faces.empty()) fail(path, "not an OBJ mesh (no 'v' or 'f' lines)");
  return m;
}

// ---- PLY ----
struct PlyProperty {
  std::string name;
  std::string type;        // scalar type, or the item type of a list
  std::string count_type;  // non-empty for lists
};
struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> props;
};

int ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

class BinaryCursor {
 public:
  BinaryCursor(std::string_view data, size_t pos, bool big_endian, const std::string& path)
      : data_(data), pos_(pos), big_(big_endian), path_(path) {}
  double read(const std::string& type, const std::string& what) {
    const int n = ply_type_size(type);
    if (pos_ + n > data_.size()) fail(path_, "truncated binary PLY data while reading " + what);
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (big_) std::reverse(b, b + n);
    auto get = [&](auto v) { std::memcpy(&v, b, sizeof v); return v; };
    if (type == "char" || type == "int8") return get(std::int8_t{});
    if (type == "uchar" || type == "uint8") return get(std::uint8_t{});
    if (type == "short" || type == "int16") return get(std::int16_t{});
    if (type == "ushort" || type == "uint16") return get(std::uint16_t{});
    if (type == "int" || type == "int32") return get(std::int32_t{});
    if (type == "uint" || type == "uint32") return get(std::uint32_t{});
    if (type == "float" || type == "float32") return get(float{});
    return get(double{});
  }
  size_t position() const { return pos_; }

 private:
  std::string_view data_;
  size_t pos_;
  bool big_;
  const std::string& path_;
};

Mesh read_ply(std::string_view data, const std::string& path, const ReadOptions& opt) {
  Lines lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  if (!lines.next(line) || line != "ply") fail(path, "not a PLY file (first line is not 'ply')");
  std::string format;
  std::vector<PlyElement> elements;
  bool header_done = false;
  while (lines.next(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    if (tok[0] == "format") {
      if (tok.size() < 2) fail(path, "bad format line");
      format = tok[1];
    } else if (tok[0] == "element") {
      if (tok.size() < 3) fail(path, "line " + std::to_string(lines.number()) + ": bad element line");
      elements.push_back({std::string(tok[1]), parse_int(tok[2], path, lines.number()), {}});
    } else if (tok[0] == "property") {
      if (elements.empty()) fail(path, "property before any element");
      PlyProperty p;
      if (tok.size() >= 5 && tok[1] == "list") {
        p.count_type = tok[2];
        p.type = tok[3];
        p.name = tok[4];
      } else if (tok.size() >= 3) {
        p.type = tok[1];
        p.name = tok[2];
      } else {
        fail(path, "line " + std::to_string(lines.number()) + ": bad property line");
      }
      if (ply_type_size(p.type) == 0 || (!p.count_type.empty() && ply_type_size(p.count_type) == 0))
        fail(path, "line " + std::to_string(lines.number()) + ": unknown PLY type");
      elements.back().props.push_back(p);
    } else if (tok[0] == "end_header") {
      header_done = true;
      break;
    }
  }
  if (!header_done) fail(path, "truncated PLY header (no end_header)");
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
    fail(path, "unknown PLY format '" + format + "'");
  Mesh m;
  long long nv_total = -1;
  for (const PlyElement& e : elements)
    if (e.name == "vertex") nv_total = e.count;
  if (nv_total < 0) fail(path, "PLY file has no vertex element");
  if (opt.report) opt.report->format = format == "ascii" ? "PLY ascii" : format == "binary_little_endian"
                                                              ? "PLY binary little-endian" : "PLY binary big-endian";
  {
    // Every entry takes at least its scalars' bytes (binary) or two characters per property (ASCII).
    long double needed = 0;
    std::string what;
    for (const PlyElement& e : elements) {
      if (e.count < 0) fail(path, "element '" + e.name + "' has a negative count");
      long double entry = 0;
      for (const PlyProperty& p : e.props)
        entry += format == "ascii" ? 2 : ply_type_size(p.count_type.empty() ? p.type : p.count_type);
      // An ASCII entry is a line even without properties (a forged count of such entries took 20 s to read;
      // found by fuzzing); a binary entry without properties holds nothing and is skipped.
      if (format == "ascii") entry = std::max<long double>(entry, 2);
      needed += entry * e.count;
      what += (what.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name + " entries";
    }
    check_counts_fit(needed, data.size() - std::min(data.size(), lines.position()), what, path);
    check_vertex_limit(nv_total, opt, path);
  }
  std::vector<int> poly;
  const bool ascii = format == "ascii";
  BinaryCursor cur(data, lines.position(), format == "binary_big_endian", path);
  std::vector<double> values;
  for (const PlyElement& e : elements) {
    int ix = -1, iy = -1, iz = -1, ir = -1, ig = -1, ib = -1, iface = -1;
    for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
      const std::string& n = e.props[k].name;
      if (n == "x") ix = k;
      if (n == "y") iy = k;
      if (n == "z") iz = k;
      if (n == "red") ir = k;
      if (n == "green") ig = k;
      if (n == "blue") ib = k;
      if ((n == "vertex_indices" || n == "vertex_index") && !e.props[k].count_type.empty()) iface = k;
    }
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    if (is_vertex && (ix < 0 || iy < 0 || iz < 0)) fail(path, "PLY vertex element lacks x, y or z");
    if (opt.capture) {
      if (!is_vertex && !is_face) note_extra(*opt.capture, "element '" + e.name + "'");
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k)
        if ((is_vertex && k != ix && k != iy && k != iz) || (is_face && k != iface))
          note_extra(*opt.capture, e.name + " property '" + e.props[k].name + "'");
    }
    const bool colors = is_vertex && ir >= 0 && ig >= 0 && ib >= 0;
    if (!ascii && e.props.empty()) continue;  // nothing stored
    for (long long i = 0; i < e.count; ++i) {
      values.clear();
      poly.clear();
      std::vector<std::string_view> ascii_tok;
      size_t t = 0;
      if (ascii) {
        do {
          if (!lines.next(line))
            fail(path, "truncated: element '" + e.name + "' announces " + std::to_string(e.count) +
                           " entries, file ends after " + std::to_string(i));
          split(line, ascii_tok);
        } while (ascii_tok.empty());
      }
      auto read_value = [&](const std::string& type) -> double {
        if (!ascii) return cur.read(type, e.name + " " + std::to_string(i));
        if (t >= ascii_tok.size())
          fail(path, "line " + std::to_string(lines.number()) + ": too few values for element " + e.name);
        return parse_double(ascii_tok[t++], path, lines.number());
      };
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
        const PlyProperty& p = e.props[k];
        if (opt.capture && is_vertex && (k == ix || k == iy || k == iz)) {
          const int axis = k == ix ? 0 : k == iy ? 1 : 2;
          const int vertex = static_cast<int>(i);
          if (ascii) {
            if (t < ascii_tok.size())
              opt.capture->text_spans.push_back({static_cast<size_t>(ascii_tok[t].data() - data.data()),
                                                 ascii_tok[t].size(), vertex, axis});
          } else {
            const char type = p.type == "float" || p.type == "float32" ? 'f'
                              : p.type == "double" || p.type == "float64" ? 'd' : 'i';
            opt.capture->binary_fields.push_back({cur.position(), vertex, axis, type, format == "binary_big_endian"});
          }
        }
        if (p.count_type.empty()) {
          values.push_back(read_value(p.type));
        } else {
          const double n = read_value(p.count_type);
          if (!(n >= 0 && n <= 1e6) || n != std::floor(n)) fail(path, "bad list length in element " + e.name);
          values.push_back(0);
          for (int q = 0; q < static_cast<int>(n); ++q) {
            const double idx = read_value(p.type);
            if (k == iface) {
              if (!(idx >= 0 && idx < static_cast<double>(nv_total)) || idx != std::floor(idx))
                fail(path, "face " + std::to_string(i) + " references vertex " +
                               (std::isfinite(idx) && std::abs(idx) < 1e18 ? std::to_string(static_cast<long long>(idx))
                                                                          : std::string("NaN or infinity")) +
                               ", out of range or not an integer (" + std::to_string(nv_total) + " vertices)");
              poly.push_back(static_cast<int>(idx));
            }
          }
        }
      }
      if (is_vertex) {
        m.points.push_back({values[ix], values[iy], values[iz]});
        if (colors) {
          const bool is_float = e.props[ir].type.find("float") == 0 || e.props[ir].type == "double";
          auto c8 = [&](double v) { return to_channel(is_float ? v * 255.0 + 0.5 : v); };
          m.colors.push_back({c8(values[ir]), c8(values[ig]), c8(values[ib])});
        }
      } else if (is_face && iface >= 0) {
        add_polygon(m, poly, opt, path, ascii ? lines.number() : static_cast<int>(i));
      }
    }
  }
  return m;
}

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

// Text with a UTF-16 byte-order mark, as some Windows exporters write it, becomes the same text in 8 bits
// (characters outside ASCII, which only comments and names can hold, become '?').
std::string decode_utf16(std::string_view data) {
  const bool big = static_cast<unsigned char>(data[0]) == 0xfe;
  std::string out;
  out.reserve(data.size() / 2);
  for (size_t i = 2; i + 1 < data.size(); i += 2) {
    const unsigned hi = static_cast<unsigned char>(data[big ? i : i + 1]);
    const unsigned lo = static_cast<unsigned char>(data[big ? i + 1 : i]);
    const unsigned c = hi << 8 | lo;
    out += c < 128 ? static_cast<char>(c) : '?';
  }
  return out;
}

bool has_utf16_bom(std::string_view d) {
  return d.size() >= 2 && ((static_cast<unsigned char>(d[0]) == 0xfe && static_cast<unsigned char>(d[1]) == 0xff) ||
                           (static_cast<unsigned char>(d[0]) == 0xff && static_cast<unsigned char>(d[1]) == 0xfe));
}

void append_int(std::string& out, long long v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

Mesh parse_mesh(std::string_view data, const std::string& path, const ReadOptions& options) {
  const std::string ext = lower_extension(path);
  if (data.empty()) fail(path, "empty file");
  Mesh m;
  try {
    std::string decoded;
    if (ext != ".stl" && ext != ".glb" && has_utf16_bom(data)) {
      decoded = decode_utf16(data);
      data = decoded;
      if (options.report) options.report->utf16 = true;
    }
    if (ext == ".off") m = read_off(data, path, options);
    else if (ext == ".obj") m = read_obj(data, path, options);
    else if (ext == ".ply") m = read_ply(data, path, options);
    else if (ext == ".stl") m = read_stl(data, path, options);
    else if (ext == ".gltf" || ext == ".glb") m = read_gltf(data, path, options);
    else fail(path, "unknown mesh format '" + ext + "' (hwm reads .obj, .off, .ply, .stl, .gltf, .glb, and .gz of the first three)");
    if (options.primitive >= 0 && ext != ".gltf" && ext != ".glb")
      fail(path, "--primitive " + std::to_string(options.primitive) + ": only a glTF file (.gltf, .glb) has primitives");
    if (options.capture && ext != ".gltf" && ext != ".glb") options.capture->bytes.assign(data);
    weld_mesh(m, options);
  } catch (const std::bad_alloc&) {
    fail(path, "not enough memory to read this file");
  } catch (const std::length_error&) {
    fail(path, "not enough memory to read this file");
  }
  if (options.validate) validate_mesh(m, path, options.opposites);
  return m;
}

// The most bytes a genuine OFF or PLY file with the counts of its header can hold: 1 MiB of header and
// comments plus 256 bytes per announced element (a vertex line with colours takes about 100), or 0 when the
// prefix holds no readable header (the reader then says why). Bounds a .gz file long before the ratio does.
static unsigned long long header_bound(std::string_view prefix, const std::string& ext) {
  Lines lines(prefix);
  std::string_view line;
  std::vector<std::string_view> tok;
  long double total = 0;
  if (ext == ".off") {
    std::vector<std::string_view> all;
    while (all.size() < 3 && lines.next(line)) {
      split(line, tok);
      all.insert(all.end(), tok.begin(), tok.end());
    }
    long long nv = 0, nf = 0;
    if (all.size() < 3 || std::from_chars(all[1].data(), all[1].data() + all[1].size(), nv).ec != std::errc() ||
        std::from_chars(all[2].data(), all[2].data() + all[2].size(), nf).ec != std::errc() || nv < 0 || nf < 0)
      return 0;
    total = static_cast<long double>(nv) + nf;
  } else if (ext == ".ply") {
    while (lines.next(line)) {
      split(line, tok);
      if (tok.size() >= 3 && tok[0] == "element") {
        long long n = 0;
        if (std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), n).ec != std::errc() || n < 0) return 0;
        total += n;
      }
      if (!tok.empty() && tok[0] == "end_header") break;
    }
  } else {
    return 0;
  }
  const long double b = (1 << 20) + 256.0L * total;
  return b > 1e18L ? 0 : static_cast<unsigned long long>(b);
}

Mesh read_mesh(const std::string& path, const ReadOptions& options) {
  if (lower_extension(path) == ".stl" && path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0)
    fail(path, "compressed STL is not supported; decompress it first");
  std::unique_ptr<FileBytes> data;
  try {
    const std::string ext = lower_extension(path);
    data = std::make_unique<FileBytes>(path, [&](std::string_view prefix) { return header_bound(prefix, ext); });
  } catch (const std::bad_alloc&) {
    fail(path, "not enough memory to read this file");
  }
  return parse_mesh(data->view(), path, options);
}

namespace {

// Appends lines 0 .. n - 1 (each written by `line(text, i)`) to `out`, handing `out` to `drain` whenever it
// holds kChunk bytes or more. Many lines are formatted in blocks at once (a pipeline: blocks formatted in
// parallel, appended in order), so the text is the sequential one.
constexpr size_t kChunk = 1 << 20;
template <class Line>
void emit_lines(size_t n, std::string& out, const std::function<void(std::string&)>& drain, const Line& line) {
  constexpr size_t kBlock = 8192;
  if (n < 4 * kBlock) {
    for (size_t i = 0; i < n; ++i) {
      line(out, i);
      if (drain && out.size() >= kChunk) drain(out);
    }
    return;
  }
  size_t next = 0;
  using Range = std::pair<size_t, size_t>;
  tbb::parallel_pipeline(
      8,
      tbb::make_filter<void, Range>(tbb::filter_mode::serial_in_order,
                                    [&](tbb::flow_control& fc) {
                                      if (next >= n) {
                                        fc.stop();
                                        return Range{};
                                      }
                                      const Range r{next, std::min(n, next + kBlock)};
                                      next = r.second;
                                      return r;
                                    }) &
          tbb::make_filter<Range, std::string>(tbb::filter_mode::parallel,
                                               [&](Range r) {
                                                 std::string text;
                                                 text.reserve((r.second - r.first) * 72);
                                                 for (size_t i = r.first; i < r.second; ++i) line(text, i);
                                                 return text;
                                               }) &
          tbb::make_filter<std::string, void>(tbb::filter_mode::serial_in_order, [&](std::string text) {
            out += text;
            if (drain && out.size() >= kChunk) drain(out);
          }));
}

// How a format writes one triangle: "3 a b c" (OFF and ASCII PLY, 0-based), "f a b c" (OBJ, 1-based) or a
// binary PLY record.
enum class FaceStyle { kCount, kObj, kBinary };
FaceStyle face_style(const std::string& extension, const WriteOptions& opt) {
  if (extension == ".obj") return FaceStyle::kObj;
  if (extension == ".ply" && opt.binary) return FaceStyle::kBinary;
  if (extension == ".off" || extension == ".ply") return FaceStyle::kCount;
  throw Error("unknown output format '" + extension + "' (hwm writes .obj, .off and .ply)");
}
// Formatted in a buffer of its own and appended once (a face is a handful of short pieces).
void append_face(std::string& o, const Tri& t, FaceStyle style) {
  char buf[48];
  char* p = buf;
  if (style == FaceStyle::kBinary) {
    *p++ = static_cast<char>(3);
    std::memcpy(p, t.data(), 12);
    o.append(buf, p + 12);
    return;
  }
  const long long base = style == FaceStyle::kObj ? 1 : 0;
  *p++ = style == FaceStyle::kObj ? 'f' : '3';
  for (int k = 0; k < 3; ++k) {
    *p++ = ' ';
    p = std::to_chars(p, buf + sizeof buf, t[k] + base).ptr;
  }
  *p++ = '\n';
  o.append(buf, p);
}

// Appends faces `from` .. end of `m` in `style` (the face section, or the rest of one), draining as
// emit_lines does.
void emit_faces(const MeshView& m, FaceStyle style, size_t from, std::string& out,
                const std::function<void(std::string&)>& drain) {
  emit_lines(m.faces.size() - std::min(from, m.faces.size()), out, drain,
             [&](std::string& o, size_t i) { append_face(o, m.faces[from + i], style); });
}

// Formats `m` into `out`, handing `out` to `drain` (which empties it) whenever it holds 1 MiB or more, and
// once at the end; without a drain, `out` receives the whole text. Without `with_faces`, the text stops
// before the face section (which is always the last).
void format_into(const MeshView& m, const std::string& extension, const WriteOptions& opt, std::string& out,
                 const std::function<void(std::string&)>& drain, bool with_faces = true) {
  const FaceStyle style = face_style(extension, opt);
  if (drain) out.reserve(kChunk + (1 << 20));
  else out.reserve(m.points.size() * 64 + m.faces.size() * 24);
  const bool colors = m.colors.size() == m.points.size() && !m.colors.empty();
  const size_t nv = m.points.size();
  if (extension == ".off") {
    out += colors ? "COFF\n" : "OFF\n";
    append_int(out, m.num_vertices());
    out += ' ';
    append_int(out, m.num_faces());
    out += " 0\n";
    emit_lines(nv, out, drain, [&](std::string& o, size_t v) {
      append_point(o, m.points[v], opt.precision);
      if (colors) {
        for (int k = 0; k < 3; ++k) {
          o += ' ';
          append_int(o, m.colors[v][k]);
        }
        o += " 255";
      }
      o += '\n';
    });
  } else if (extension == ".obj") {
    emit_lines(nv, out, drain, [&](std::string& o, size_t v) {
      o += "v ";
      append_point(o, m.points[v], opt.precision);
      if (colors) {
        for (int k = 0; k < 3; ++k) {
          o += ' ';
          append_double(o, m.colors[v][k] / 255.0, 4);
        }
      }
      o += '\n';
    });
  } else {
    out += "ply\nformat ";
    out += opt.binary ? "binary_little_endian" : "ascii";
    out += " 1.0\ncomment written by hwm\nelement vertex ";
    append_int(out, m.num_vertices());
    out += "\nproperty double x\nproperty double y\nproperty double z\n";
    if (colors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out += "element face ";
    append_int(out, m.num_faces());
    out += "\nproperty list uchar int vertex_indices\nend_header\n";
    if (opt.binary) {
      static_assert(std::endian::native == std::endian::little, "binary PLY writer assumes a little-endian host");
      emit_lines(nv, out, drain, [&](std::string& o, size_t v) {
        const Vec3 p = round_to_digits(m.points[v], opt.precision);
        o.append(reinterpret_cast<const char*>(&p.x), 8);
        o.append(reinterpret_cast<const char*>(&p.y), 8);
        o.append(reinterpret_cast<const char*>(&p.z), 8);
        if (colors) o.append(reinterpret_cast<const char*>(m.colors[v].data()), 3);
      });
    } else {
      emit_lines(nv, out, drain, [&](std::string& o, size_t v) {
        append_point(o, m.points[v], opt.precision);
        if (colors) {
          for (int k = 0; k < 3; ++k) {
            o += ' ';
            append_int(o, m.colors[v][k]);
          }
        }
        o += '\n';
      });
    }
  }
  if (with_faces) emit_faces(m, style, 0, out, drain);
  if (drain && !out.empty()) drain(out);
}

// Checks what write_mesh checks of a path before formatting anything; returns the lowercase extension.
std::string writable_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0)
    throw Error(path + ": writing compressed files is not supported");
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".gltf" && ext != ".glb")
    throw Error(path + ": unknown output format '" + ext + "' (hwm writes .obj, .off, .ply, .gltf and .glb)");
  return ext;
}

}  // namespace

std::string format_mesh(const Mesh& m, const std::string& extension, const WriteOptions& opt) {
  std::string out;
  format_into(m, extension, opt, out, {});
  return out;
}

void write_mesh(const MeshView& mesh, const std::string& path, const WriteOptions& options) {
  MeshFileWriter(mesh, path, options).commit();
}

FormattedFaces format_faces(std::span<const Tri> faces, const std::string& path, const WriteOptions& options) {
  const std::string ext = writable_extension(path);
  if (ext == ".gltf" || ext == ".glb") return {};  // a binary buffer, built whole by the writer
  const FaceStyle style = face_style(ext, options);
  FormattedFaces f;
  f.text.reserve(faces.size() * 24);
  emit_faces(MeshView({}, faces), style, 0, f.text, {});
  f.count = faces.size();
  return f;
}

MeshFileWriter::MeshFileWriter(const MeshView& mesh, const std::string& path, const WriteOptions& options,
                               const FormattedFaces* ahead) {
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (!is_finite(mesh.points[v]))
      throw Error(path + ": refusing to write: vertex " + std::to_string(v) + " has a non-finite coordinate");
  const std::string ext = writable_extension(path);
  if (ahead && ahead->count > mesh.faces.size())
    throw Error(path + ": internal: " + std::to_string(ahead->count) + " faces formatted ahead, the mesh has " +
                std::to_string(mesh.faces.size()));
  file_ = std::make_unique<AtomicFileWriter>(path);
  if (ext == ".gltf" || ext == ".glb") {
    std::vector<Vec3> points(mesh.points.begin(), mesh.points.end());
    if (options.precision > 0)
      for (Vec3& p : points) p = round_to_digits(p, options.precision);
    file_->write(format_plain_gltf(points, mesh.faces, ext == ".glb"));
    return;
  }
  // Formatted a megabyte at a time into the temporary file: the text of a large mesh is never held whole.
  std::string buffer;
  const auto drain = [&](std::string& piece) {
    file_->write(piece);
    piece.clear();
  };
  format_into(mesh, ext, options, buffer, drain, ahead == nullptr);
  if (ahead) {
    file_->write(ahead->text);
    emit_faces(mesh, face_style(ext, options), ahead->count, buffer, drain);
    if (!buffer.empty()) drain(buffer);
  }
}

MeshFileWriter::~MeshFileWriter() = default;

void MeshFileWriter::commit() { file_->commit(); }

}  // namespace hwm
