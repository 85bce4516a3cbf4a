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

struct PlyHeader {
  std::string format;
  std::vector<PlyElement> elements;
  long long vertices = -1;
};

// The header up to end_header: the format, the elements and their properties.
PlyHeader read_ply_header(Lines& lines, const std::string& path) {
  std::string_view line;
  std::vector<std::string_view> tok;
  if (!lines.next(line) || line != "ply") fail(path, "not a PLY file (first line is not 'ply')");
  PlyHeader h;
  bool header_done = false;
  while (lines.next(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    if (tok[0] == "format") {
      if (tok.size() < 2) fail(path, "bad format line");
      h.format = tok[1];
    } else if (tok[0] == "element") {
      if (tok.size() < 3) fail(path, "line " + std::to_string(lines.number()) + ": bad element line");
      h.elements.push_back({std::string(tok[1]), parse_int(tok[2], path, lines.number()), {}});
    } else if (tok[0] == "property") {
      if (h.elements.empty()) fail(path, "property before any element");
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
      h.elements.back().props.push_back(p);
    } else if (tok[0] == "end_header") {
      header_done = true;
      break;
    }
  }
  if (!header_done) fail(path, "truncated PLY header (no end_header)");
  if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian")
    fail(path, "unknown PLY format '" + h.format + "'");
  for (const PlyElement& e : h.elements)
    if (e.name == "vertex") h.vertices = e.count;
  if (h.vertices < 0) fail(path, "PLY file has no vertex element");
  return h;
}

// Every entry takes at least its scalars' bytes (binary) or two characters per property (ASCII): counts that
// the rest of the file cannot hold are refused before anything is allocated.
void check_ply_counts(const PlyHeader& h, size_t bytes_left, const ReadOptions& opt, const std::string& path) {
  long double needed = 0;
  std::string what;
  for (const PlyElement& e : h.elements) {
    if (e.count < 0) fail(path, "element '" + e.name + "' has a negative count");
    long double entry = 0;
    for (const PlyProperty& p : e.props) entry += h.format == "ascii" ? 2 : ply_type_size(p.count_type.empty() ? p.type : p.count_type);
    // An ASCII entry is a line even without properties (a forged count of such entries took 20 s to read;
    // found by fuzzing); a binary entry without properties holds nothing and is skipped.
    if (h.format == "ascii") entry = std::max<long double>(entry, 2);
    needed += entry * e.count;
    what += (what.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name + " entries";
  }
  check_counts_fit(needed, bytes_left, what, path);
  check_vertex_limit(h.vertices, opt, path);
}

// Where an element's properties of interest are: positions, colours, the face list.
struct PlyColumns {
  int x = -1, y = -1, z = -1, r = -1, g = -1, b = -1, face = -1;
  explicit PlyColumns(const PlyElement& e) {
    for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
      const std::string& n = e.props[k].name;
      if (n == "x") x = k;
      if (n == "y") y = k;
      if (n == "z") z = k;
      if (n == "red") r = k;
      if (n == "green") g = k;
      if (n == "blue") b = k;
      if ((n == "vertex_indices" || n == "vertex_index") && !e.props[k].count_type.empty()) face = k;
    }
  }
};

// The body of a PLY file, element after element, into a mesh (the asset's capture noted on the way).
class PlyBody {
 public:
  PlyBody(std::string_view data, Lines& lines, const PlyHeader& h, const ReadOptions& opt, const std::string& path)
      : data_(data), lines_(lines), h_(h), opt_(opt), path_(path), ascii_(h.format == "ascii"),
        cur_(data, lines.position(), h.format == "binary_big_endian", path) {}

  void read_element(const PlyElement& e, Mesh& m) {
    const PlyColumns c(e);
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    if (is_vertex && (c.x < 0 || c.y < 0 || c.z < 0)) fail(path_, "PLY vertex element lacks x, y or z");
    if (opt_.capture) {
      if (!is_vertex && !is_face) note_extra(*opt_.capture, "element '" + e.name + "'");
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k)
        if ((is_vertex && k != c.x && k != c.y && k != c.z) || (is_face && k != c.face))
          note_extra(*opt_.capture, e.name + " property '" + e.props[k].name + "'");
    }
    const bool colors = is_vertex && c.r >= 0 && c.g >= 0 && c.b >= 0;
    if (!ascii_ && e.props.empty()) return;  // nothing stored
    for (long long i = 0; i < e.count; ++i) {
      read_entry(e, c, i, is_vertex);
      if (is_vertex) {
        m.points.push_back({values_[c.x], values_[c.y], values_[c.z]});
        if (colors) {
          const bool is_float = e.props[c.r].type.find("float") == 0 || e.props[c.r].type == "double";
          auto c8 = [&](double v) { return to_channel(is_float ? v * 255.0 + 0.5 : v); };
          m.colors.push_back({c8(values_[c.r]), c8(values_[c.g]), c8(values_[c.b])});
        }
      } else if (is_face && c.face >= 0) {
        add_polygon(m, poly_, opt_, path_, ascii_ ? lines_.number() : static_cast<int>(i));
      }
    }
  }

 private:
  // Entry i of `e` into values_ (a list as 0) and, for the face list, poly_.
  void read_entry(const PlyElement& e, const PlyColumns& c, long long i, bool is_vertex) {
    values_.clear();
    poly_.clear();
    t_ = 0;
    if (ascii_) {
      std::string_view line;
      do {
        if (!lines_.next(line))
          fail(path_, "truncated: element '" + e.name + "' announces " + std::to_string(e.count) +
                          " entries, file ends after " + std::to_string(i));
        split(line, tok_);
      } while (tok_.empty());
    }
    for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
      const PlyProperty& p = e.props[k];
      if (opt_.capture && is_vertex && (k == c.x || k == c.y || k == c.z)) capture_coordinate(p, k == c.x ? 0 : k == c.y ? 1 : 2, i);
      if (p.count_type.empty()) {
        values_.push_back(value(p.type, e, i));
        continue;
      }
      const double n = value(p.count_type, e, i);
      if (!(n >= 0 && n <= 1e6) || n != std::floor(n)) fail(path_, "bad list length in element " + e.name);
      values_.push_back(0);
      for (int q = 0; q < static_cast<int>(n); ++q) {
        const double idx = value(p.type, e, i);
        if (k != c.face) continue;
        const double nv = static_cast<double>(h_.vertices);
        if (!(idx >= 0 && idx < nv) || idx != std::floor(idx))
          fail(path_, "face " + std::to_string(i) + " references vertex " +
                          (std::isfinite(idx) && std::abs(idx) < 1e18 ? std::to_string(static_cast<long long>(idx))
                                                                     : std::string("NaN or infinity")) +
                          ", out of range or not an integer (" + std::to_string(h_.vertices) + " vertices)");
        poly_.push_back(static_cast<int>(idx));
      }
    }
  }

  double value(const std::string& type, const PlyElement& e, long long i) {
    if (!ascii_) return cur_.read(type, e.name + " " + std::to_string(i));
    if (t_ >= tok_.size()) fail(path_, "line " + std::to_string(lines_.number()) + ": too few values for element " + e.name);
    return parse_double(tok_[t_++], path_, lines_.number());
  }

  // Where vertex i's coordinate `axis` is in the file, for an output that keeps every other byte.
  void capture_coordinate(const PlyProperty& p, int axis, long long i) {
    const int vertex = static_cast<int>(i);
    if (ascii_) {
      if (t_ < tok_.size())
        opt_.capture->text_spans.push_back({static_cast<size_t>(tok_[t_].data() - data_.data()), tok_[t_].size(), vertex, axis});
    } else {
      const char type = p.type == "float" || p.type == "float32" ? 'f' : p.type == "double" || p.type == "float64" ? 'd' : 'i';
      opt_.capture->binary_fields.push_back({cur_.position(), vertex, axis, type, h_.format == "binary_big_endian"});
    }
  }

  std::string_view data_;
  Lines& lines_;
  const PlyHeader& h_;
  const ReadOptions& opt_;
  const std::string& path_;
  const bool ascii_;
  BinaryCursor cur_;
  std::vector<double> values_;
  std::vector<int> poly_;
  std::vector<std::string_view> tok_;
  size_t t_ = 0;  // the next ASCII token of the entry
};

}  // namespace

Mesh read_ply(std::string_view data, const std::string& path, const ReadOptions& opt) {
  Lines lines(data);
  const PlyHeader h = read_ply_header(lines, path);
  if (opt.report)
    opt.report->format = h.format == "ascii" ? "PLY ascii"
                         : h.format == "binary_little_endian" ? "PLY binary little-endian" : "PLY binary big-endian";
  check_ply_counts(h, data.size() - std::min(data.size(), lines.position()), opt, path);
  Mesh m;
  PlyBody body(data, lines, h, opt, path);
  for (const PlyElement& e : h.elements) body.read_element(e, m);
  return m;
}

}  // namespace hwm::io_detail
