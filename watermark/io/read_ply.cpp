// PLY, ASCII and binary (little and big endian): the vertex and face elements with any property types, colours,
// and the other elements and properties noted for the asset.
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

}  // namespace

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

}  // namespace hwm::io_detail
