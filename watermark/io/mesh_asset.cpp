#include "io/mesh_asset.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/file_names.h"
#include "io/number_text.h"
#include "core/mesh_stats.h"
#include "io/gltf_io.h"
#include "remesh/transfer.h"

namespace hwm {

namespace {

bool is_gltf(const std::string& ext) { return ext == ".gltf" || ext == ".glb"; }

// Every file of an output (a .gltf, its .bin, its images) in its temporary, formatted before any is committed.
std::vector<std::unique_ptr<AtomicFileWriter>> formatted(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::unique_ptr<AtomicFileWriter>> out;
  for (const auto& [path, bytes] : files) {
    out.push_back(std::make_unique<AtomicFileWriter>(path));
    out.back()->write(bytes);
  }
  return out;
}

void commit_all(const std::vector<std::unique_ptr<AtomicFileWriter>>& files) {
  for (const auto& f : files) f->commit();
}

// Whether write_mesh carries this extra of the file to `out` (it writes vertex colours, except to glTF).
bool carried_by_write_mesh(const std::string& extra, const std::string& out) {
  const std::string e = lower_extension(out);
  return !is_gltf(e) && (extra == "vertex property 'red'" || extra == "vertex property 'green'" ||
                         extra == "vertex property 'blue'" || extra == "vertex colours");
}

double coordinate(const Vec3& p, int axis) { return axis == 0 ? p.x : axis == 1 ? p.y : p.z; }

// The file's text with each coordinate span replaced by the new value, everything between copied.
std::string spliced_text(const MeshAsset& a, std::span<const Vec3> surface, int precision) {
  const std::string& in = a.capture.bytes;
  std::string out;
  out.reserve(in.size() + in.size() / 8);
  size_t at = 0;
  for (const FileCapture::TextSpan& s : a.capture.text_spans) {
    out.append(in, at, s.offset - at);
    const Vec3& p = surface[a.surface_of[s.vertex]];
    if (s.axis < 0) append_point(out, p, precision);
    else append_double(out, coordinate(p, s.axis), precision);
    at = s.offset + s.length;
  }
  out.append(in, at, std::string::npos);
  return out;
}

// The binary PLY's bytes with x, y and z overwritten in place; `rounded` says whether float32 rounding moved one.
std::string patched_binary(const MeshAsset& a, std::span<const Vec3> surface, const std::string& out_path, bool& rounded) {
  std::string bytes = a.capture.bytes;
  rounded = false;
  for (const FileCapture::BinaryField& f : a.capture.binary_fields) {
    const double v = coordinate(surface[a.surface_of[f.vertex]], f.axis);
    unsigned char b[8];
    int n = 0;
    if (f.type == 'f') {
      const float x = static_cast<float>(v);
      rounded = rounded || static_cast<double>(x) != v;
      std::memcpy(b, &x, 4);
      n = 4;
    } else if (f.type == 'd') {
      std::memcpy(b, &v, 8);
      n = 8;
    } else {
      throw Error(out_path + ": " + a.path + " stores its coordinates as integers: the marked positions cannot be written "
                             "back into it (write a .ply of another name from a float or double file, or another format)");
    }
    if (f.big_endian) std::reverse(b, b + n);
    std::memcpy(bytes.data() + f.offset, b, n);
  }
  return bytes;
}

// An OBJ's vt and vn carried onto its remesh: the file's corners (v, vt, vn) are its vertices for the
// transfer, and the remesh is written with a v line per remeshed vertex, a vt and a vn line per vertex of the
// transfer (a seam's copies get their own), faces v/vt/vn, and the input's mtllib and first usemtl lines.
void write_obj_remesh(const MeshAsset& asset, const Mesh& surface, const Mesh& remeshed, bool normalized,
                      const std::string& out, const WriteOptions& wo, std::vector<std::string>* notes) {
  const FileCapture& c = asset.capture;
  bool uv = !c.obj_uvs.empty(), normal = !c.obj_normals.empty();
  for (const auto& k : c.obj_corners) uv = uv && k[1] >= 0, normal = normal && k[2] >= 0;
  Mesh file;
  std::map<std::array<int, 3>, int> vertex_of;
  std::vector<VertexAttribute> attributes;
  if (uv) attributes.push_back({"TEXCOORD_0", 2, false, {}});
  if (normal) attributes.push_back({"NORMAL", 3, false, {}});
  for (size_t i = 0; i < c.obj_corners.size(); i += 3) {
    Tri t;
    for (int k = 0; k < 3; ++k) {
      std::array<int, 3> key = c.obj_corners[i + k];
      if (!uv) key[1] = -1;
      if (!normal) key[2] = -1;
      const auto [it, added] = vertex_of.emplace(key, file.num_vertices());
      if (added) {
        if (key[0] >= static_cast<int>(asset.surface_of.size())) throw Error(out + ": internal: an OBJ corner past the vertices");
        file.points.push_back(surface.points[asset.surface_of[key[0]]]);
        if (uv) attributes[0].values.insert(attributes[0].values.end(), {c.obj_uvs[key[1]][0], c.obj_uvs[key[1]][1]});
        if (normal)
          attributes.back().values.insert(attributes.back().values.end(),
                                          {c.obj_normals[key[2]][0], c.obj_normals[key[2]][1], c.obj_normals[key[2]][2]});
      }
      t[k] = it->second;
    }
    file.faces.push_back(t);
  }
  if (normalized) normalize_to_unit_sphere(file);
  const TransferredMesh t = transfer_attributes(remeshed, file.points, file.faces, attributes);
  std::string o = "# remeshed by hwm from " + asset.path + "\n";
  for (const std::string& l : c.obj_material_lines) o += l + "\n";
  for (const Vec3& p : remeshed.points) {
    o += "v ";
    append_point(o, p, wo.precision);
    o += '\n';
  }
  for (const VertexAttribute& a : t.attributes)
    for (size_t v = 0; v < t.points.size(); ++v) {
      o += a.name == "NORMAL" ? "vn" : "vt";
      for (int k = 0; k < a.components; ++k) o += ' ', append_double(o, a.values[v * a.components + k], wo.precision);
      o += '\n';
    }
  for (const Tri& f : t.faces) {
    o += 'f';
    for (int v : f) {
      o += ' ' + std::to_string(t.surface_of[v] + 1);
      if (uv || normal) o += '/' + (uv ? std::to_string(v + 1) : std::string()) + (normal ? "/" + std::to_string(v + 1) : std::string());
    }
    o += '\n';
  }
  write_file_atomically(out, o);
  if (notes)
    notes->push_back(std::string("carried onto the remesh: ") + (uv ? "vt" : "") + (uv && normal ? " and " : "") +
                     (normal ? "vn" : "") + "; " + std::to_string(t.seam_copies) + " vertices split along the input's seams" +
                     (c.obj_material_lines.empty() ? std::string() : ", its mtllib and first usemtl kept"));
}

}  // namespace

bool MeshAsset::keeps(const std::string& out, bool binary) const {
  const std::string e = lower_extension(out);
  if (out.size() > 3 && out.compare(out.size() - 3, 3, ".gz") == 0) return false;
  if (is_gltf(extension)) return is_gltf(e) && capture.gltf != nullptr;
  if (binary && extension == ".ply" && capture.binary_fields.empty()) return false;  // ASCII asked as binary
  return e == extension && (extension == ".obj" || extension == ".ply") && !capture.bytes.empty();
}

std::vector<std::string> MeshAsset::lost_by_plain_write(const std::string& out) const {
  std::vector<std::string> lost;
  for (const std::string& e : capture.extras)
    if (!carried_by_write_mesh(e, out)) lost.push_back(e);
  if (welded_copies > 0)
    lost.push_back(std::to_string(welded_copies) + " copies of vertices (seams) written as one vertex each");
  return lost;
}

std::string MeshAsset::lost_note(const std::string& out) const {
  const std::vector<std::string> lost = lost_by_plain_write(out);
  if (lost.empty()) return {};
  std::string n = "not carried by " + out + " (written from the surface): ";
  for (size_t i = 0; i < lost.size(); ++i) n += (i ? ", " : "") + lost[i];
  return n;
}

Mesh read_asset(const std::string& path, const ReadOptions& options, MeshAsset& asset) {
  asset = MeshAsset();
  asset.path = path;
  asset.extension = lower_extension(path);
  ReadOptions ro = options;
  ro.capture = &asset.capture;
  ro.weld_map = &asset.surface_of;
  ReadReport local;
  if (!ro.report) ro.report = &local;
  Mesh m = read_mesh(path, ro);
  asset.welded_copies = ro.report->welded_copies;
  return m;
}

AssetFileWriter::AssetFileWriter(const MeshAsset& asset, std::span<const Vec3> surface, const std::string& out,
                                 const AssetWriteOptions& options, std::vector<std::string>* notes) {
  if (!asset.keeps(out)) throw Error(out + ": internal: the asset of " + asset.path + " does not write this format");
  if (options.draco_bits > 0 && !is_gltf(asset.extension))
    throw ParameterError("--draco-bits: only a glTF output (.glb, .gltf) can be Draco-compressed");
  if (options.recompute_normals && !is_gltf(asset.extension))
    throw ParameterError("--recompute-normals: only a glTF's NORMAL is recomputed (an OBJ's vn and a PLY's nx, ny, nz "
                         "are kept as they are)");
  for (size_t v = 0; v < surface.size(); ++v)
    if (!is_finite(surface[v]))
      throw Error(out + ": refusing to write: vertex " + std::to_string(v) + " has a non-finite coordinate");
  const int surface_count = static_cast<int>(surface.size());
  for (int s : asset.surface_of)
    if (s < 0 || s >= surface_count) throw Error(out + ": internal: the surface has fewer points than the file's vertices name");
  std::vector<std::pair<std::string, std::string>> files;
  if (is_gltf(asset.extension)) {
    std::vector<Vec3> file_points(asset.surface_of.size());
    for (size_t i = 0; i < file_points.size(); ++i) {
      file_points[i] = round_to_digits(surface[asset.surface_of[i]], options.precision);
    }
    GltfWriteOptions go;
    go.draco_bits = options.draco_bits;
    go.recompute_normals = options.recompute_normals;
    files = format_gltf(*asset.capture.gltf, file_points, out, go, notes);
  } else if (!asset.capture.binary_fields.empty()) {
    bool rounded = false;
    files.emplace_back(out, patched_binary(asset, surface, out, rounded));
    if (rounded && notes) notes->push_back("the PLY stores float32 coordinates: the marked positions were rounded to float32");
    if (options.precision > 0 && notes) notes->push_back("--precision does not apply to a binary PLY (its coordinates keep their type)");
  } else {
    files.emplace_back(out, spliced_text(asset, surface, options.precision));
  }
  files_ = formatted(files);
}

AssetFileWriter::~AssetFileWriter() = default;

void AssetFileWriter::commit() { commit_all(files_); }

void write_surface(const MeshAsset& asset, const MeshView& surface, const std::string& out, const WriteOptions& wo,
                   const AssetWriteOptions& ao, std::vector<std::string>* notes) {
  if (asset.keeps(out, wo.binary)) {
    AssetWriteOptions o = ao;
    if (o.precision == 0) o.precision = wo.precision;
    AssetFileWriter(asset, surface.points, out, o, notes).commit();
    return;
  }
  if (ao.draco_bits > 0) throw ParameterError("--draco-bits: only a glTF output (.glb, .gltf) of a glTF input can be Draco-compressed");
  write_mesh(surface, out, wo);
  if (notes)
    if (const std::string n = asset.lost_note(out); !n.empty()) notes->push_back(n);
}

void write_version(const MeshAsset* asset, const Mesh& original, const Mesh& version, const std::string& out,
                   const WriteOptions& wo, std::vector<std::string>* notes) {
  if (asset && version.num_vertices() == original.num_vertices() && version.faces == original.faces) {
    write_surface(*asset, version, out, wo, {}, notes);
    return;
  }
  write_mesh(version, out, wo);
  if (notes && asset && asset->keeps(out))
    notes->push_back("the connectivity changed: " + out + " holds the mesh alone, not the rest of " + asset->path);
}

std::vector<std::array<float, 3>> surface_colors(const MeshAsset& asset, const Mesh& surface, std::string& why) {
  std::vector<std::array<float, 3>> out;
  if (is_gltf(asset.extension) && asset.capture.gltf) {
    std::vector<std::array<double, 3>> per_file;
    if (!gltf_base_colors(*asset.capture.gltf, per_file, why)) return {};
    out.assign(surface.points.size(), {0.8f, 0.8f, 0.82f});
    std::vector<char> set(surface.points.size(), 0);
    for (size_t i = 0; i < asset.surface_of.size() && i < per_file.size(); ++i) {
      const int s = asset.surface_of[i];
      if (s < 0 || s >= static_cast<int>(out.size()) || set[s]) continue;
      set[s] = 1;
      out[s] = {static_cast<float>(per_file[i][0]), static_cast<float>(per_file[i][1]), static_cast<float>(per_file[i][2])};
    }
    return out;
  }
  if (surface.colors.size() == surface.points.size() && !surface.colors.empty()) {
    for (const auto& c : surface.colors) out.push_back({c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f});
    return out;
  }
  why = "the file holds no texture and no vertex colours";
  return {};
}

void write_remesh(const MeshAsset& asset, const Mesh& surface, const Mesh& remeshed, bool normalized, const std::string& out,
                  const WriteOptions& wo, std::vector<std::string>* notes) {
  if (is_gltf(asset.extension) && asset.capture.gltf && asset.keeps(out)) {
    Mesh file;
    std::vector<VertexAttribute> attributes;
    gltf_primitive_data(*asset.capture.gltf, file.points, file.faces, attributes);
    if (normalized) normalize_to_unit_sphere(file);
    const TransferredMesh t = transfer_attributes(remeshed, file.points, file.faces, attributes);
    commit_all(formatted(format_gltf_replaced(*asset.capture.gltf, t, out, notes)));
    if (notes) {
      std::string carried;
      for (const VertexAttribute& a : attributes) carried += (carried.empty() ? "" : ", ") + a.name;
      notes->push_back("carried onto the remesh: " + (carried.empty() ? std::string("no attribute but POSITION") : carried) +
                       "; " + std::to_string(t.seam_copies) + " vertices split along the input's seams, materials and images kept");
    }
    return;
  }
  if (asset.extension == ".obj" && lower_extension(out) == ".obj" && !asset.capture.obj_corners.empty() &&
      (!asset.capture.obj_uvs.empty() || !asset.capture.obj_normals.empty())) {
    write_obj_remesh(asset, surface, remeshed, normalized, out, wo, notes);
    return;
  }
  Mesh result = remeshed;
  if (surface.colors.size() == surface.points.size() && !surface.colors.empty()) {
    Mesh input = surface;
    if (normalized) normalize_to_unit_sphere(input);
    VertexAttribute color{"color", 3, false, {}};
    for (const auto& c : surface.colors) color.values.insert(color.values.end(), {double(c[0]), double(c[1]), double(c[2])});
    const TransferredMesh t = transfer_attributes(remeshed, input.points, input.faces, {color});
    result.colors.assign(remeshed.points.size(), {0, 0, 0});
    std::vector<char> set(remeshed.points.size(), 0);
    for (size_t i = 0; i < t.surface_of.size(); ++i) {
      const int v = t.surface_of[i];
      if (set[v]) continue;
      set[v] = 1;
      for (int k = 0; k < 3; ++k)
        result.colors[v][k] = static_cast<std::uint8_t>(std::clamp(std::lround(t.attributes[0].values[i * 3 + k]), 0L, 255L));
    }
    if (notes) notes->push_back("vertex colours carried onto the remesh");
  }
  write_mesh(result, out, wo);
  if (notes) {
    std::vector<std::string> lost = asset.capture.extras;
    if (is_gltf(asset.extension) && !asset.keeps(out))
      lost.insert(lost.begin(), "the glTF's attributes and materials (a .glb or .gltf output carries them)");
    for (const std::string& l : lost)
      if (!carried_by_write_mesh(l, out)) notes->push_back("not carried onto the remesh: " + l);
  }
}

}  // namespace hwm
