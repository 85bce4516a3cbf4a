#include "io/mesh_io.h"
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

namespace hwm {

namespace io_detail {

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

}  // namespace io_detail

using namespace io_detail;

namespace {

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
