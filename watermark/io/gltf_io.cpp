#include "io/gltf_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <nlohmann/json.hpp>
#include <stb_image.h>
#include <tiny_gltf.h>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/file_names.h"

namespace tinygltf {
// In libtinygltf, declared by its implementation part.
std::string base64_encode(unsigned char const*, unsigned int len);
std::string base64_decode(std::string const& s);
}

namespace hwm {

namespace {
constexpr const char* kDraco = "KHR_draco_mesh_compression";
using ojson = nlohmann::ordered_json;
}

// The model as tinygltf read it, the primitive chosen, and, for a Draco primitive, its decoded attributes.
struct GltfFile {
  tinygltf::Model model;
  std::string path, folder;
  bool binary = false;
  int mesh = -1, primitive = -1;  // the first part
  // The primitives read, in order: one, or every triangle primitive of one mesh (a model its exporter split
  // by material); the file's vertices are theirs one after the other, part k's from offsets[k].
  std::vector<std::pair<int, int>> parts;
  std::vector<long long> offsets;
  struct Decoded {  // one attribute of a Draco primitive, decoded into its accessor's layout
    int accessor = -1;
    std::vector<unsigned char> bytes;
  };
  std::vector<Decoded> decoded;  // the attributes and, last, the indices; empty for a primitive without Draco
  std::string json_text;         // the file's JSON as it was, which writing patches (patched_files)
  long long max_vertices = kDefaultMaxVertices;  // ReadOptions::max_vertices, for every primitive read
  long long vertices = 0;        // the parts' POSITION counts together
};

namespace {

[[noreturn]] void gltf_fail(const std::string& path, const std::string& why) { throw MeshError(path + ": " + why); }

int component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
    default: return 0;
  }
}

std::string component_name(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "int8";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "uint8";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "int16";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "uint16";
    case TINYGLTF_COMPONENT_TYPE_INT: return "int32";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "uint32";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "float32";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "float64";
    default: return "unknown";
  }
}

// The range a normalized integer component maps onto [-1, 1] or [0, 1] with (glTF 2.0, 3.11).
double normalized_scale(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return 127;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 255;
    case TINYGLTF_COMPONENT_TYPE_SHORT: return 32767;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 65535;
    default: return 1;
  }
}

double read_component(const unsigned char* p, int type, bool normalized) {
  double v = 0;
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: { std::int8_t x; std::memcpy(&x, p, 1); v = x; break; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: { std::uint8_t x; std::memcpy(&x, p, 1); v = x; break; }
    case TINYGLTF_COMPONENT_TYPE_SHORT: { std::int16_t x; std::memcpy(&x, p, 2); v = x; break; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t x; std::memcpy(&x, p, 2); v = x; break; }
    case TINYGLTF_COMPONENT_TYPE_INT: { std::int32_t x; std::memcpy(&x, p, 4); v = x; break; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t x; std::memcpy(&x, p, 4); v = x; break; }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float x; std::memcpy(&x, p, 4); v = x; break; }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: { std::memcpy(&v, p, 8); break; }
  }
  if (normalized && type != TINYGLTF_COMPONENT_TYPE_FLOAT) v = std::max(v / normalized_scale(type), -1.0);
  return v;
}

// Stores v in the component's type (integers rounded to nearest and clamped); returns the value stored.
double write_component(unsigned char* p, int type, bool normalized, double v) {
  if (type == TINYGLTF_COMPONENT_TYPE_FLOAT) {
    const float f = static_cast<float>(v);
    std::memcpy(p, &f, 4);
    return f;
  }
  if (type == TINYGLTF_COMPONENT_TYPE_DOUBLE) {
    std::memcpy(p, &v, 8);
    return v;
  }
  const double scale = normalized ? normalized_scale(type) : 1;
  auto put = [&](auto zero) {
    using T = decltype(zero);
    const double q = std::clamp(std::nearbyint(v * scale), static_cast<double>(std::numeric_limits<T>::min()),
                                static_cast<double>(std::numeric_limits<T>::max()));
    const T x = static_cast<T>(q);
    std::memcpy(p, &x, sizeof x);
  };
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: put(std::int8_t{}); break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: put(std::uint8_t{}); break;
    case TINYGLTF_COMPONENT_TYPE_SHORT: put(std::int16_t{}); break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: put(std::uint16_t{}); break;
    case TINYGLTF_COMPONENT_TYPE_INT: put(std::int32_t{}); break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: put(std::uint32_t{}); break;
  }
  return read_component(p, type, normalized);
}

// Where an accessor's elements lie: the bytes of element i start at base + i * stride.
struct Elements {
  unsigned char* base = nullptr;
  size_t stride = 0, count = 0;
  int components = 0, type = 0;
  bool normalized = false;
};

Elements elements_of(tinygltf::Model& model, int accessor_index, const GltfFile& file, const std::string& what) {
  const std::string& path = file.path;
  if (accessor_index < 0 || accessor_index >= static_cast<int>(model.accessors.size()))
    gltf_fail(path, what + ": accessor " + std::to_string(accessor_index) + " does not exist");
  const tinygltf::Accessor& a = model.accessors[accessor_index];
  Elements e;
  e.count = a.count;
  e.type = a.componentType;
  e.normalized = a.normalized;
  e.components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  const int csize = component_size(a.componentType);
  if (e.components <= 0 || csize == 0) gltf_fail(path, what + ": accessor " + std::to_string(accessor_index) + " has an unknown type");
  if (a.sparse.isSparse) gltf_fail(path, what + ": sparse accessors are not supported");
  // A Draco primitive's accessors have no bufferView: their decoded bytes are held beside the model.
  for (const GltfFile::Decoded& d : file.decoded)
    if (d.accessor == accessor_index) {
      e.base = const_cast<unsigned char*>(d.bytes.data());
      e.stride = static_cast<size_t>(csize) * e.components;
      if (d.bytes.size() < e.stride * e.count) gltf_fail(path, what + ": Draco data shorter than its accessor");
      return e;
    }
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size()))
    gltf_fail(path, what + ": accessor " + std::to_string(accessor_index) + " has no data (no bufferView)");
  const tinygltf::BufferView& v = model.bufferViews[a.bufferView];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(model.buffers.size()))
    gltf_fail(path, what + ": bufferView " + std::to_string(a.bufferView) + " names no buffer");
  tinygltf::Buffer& b = model.buffers[v.buffer];
  e.stride = v.byteStride ? v.byteStride : static_cast<size_t>(csize) * e.components;
  const size_t element = static_cast<size_t>(csize) * e.components;
  const size_t start = v.byteOffset + a.byteOffset;
  if (e.count > 0 && (start + (e.count - 1) * e.stride + element > v.byteOffset + v.byteLength ||
                      v.byteOffset + v.byteLength > b.data.size()))
    gltf_fail(path, what + ": accessor " + std::to_string(accessor_index) + " reaches beyond its buffer");
  e.base = b.data.data() + start;
  return e;
}

bool has_draco(const tinygltf::Primitive& p) { return p.extensions.count(kDraco) > 0; }

int mode_of(const tinygltf::Primitive& p) { return p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode; }

// Decodes a Draco primitive's attributes into the layout of their accessors (and its faces into an index
// list), held in file.decoded.
void decode_draco(GltfFile& file, const tinygltf::Primitive& prim) {
  const std::string& path = file.path;
  const tinygltf::Value& ext = prim.extensions.at(kDraco);
  const tinygltf::Value& bv = ext.Get("bufferView");
  const tinygltf::Value& attrs = ext.Get("attributes");
  if (!bv.IsInt() || !attrs.IsObject()) gltf_fail(path, std::string(kDraco) + ": the extension lacks bufferView or attributes");
  const int view = bv.GetNumberAsInt();
  if (view < 0 || view >= static_cast<int>(file.model.bufferViews.size()))
    gltf_fail(path, std::string(kDraco) + ": bufferView " + std::to_string(view) + " does not exist");
  const tinygltf::BufferView& v = file.model.bufferViews[view];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(file.model.buffers.size()) ||
      v.byteOffset + v.byteLength > file.model.buffers[v.buffer].data.size())
    gltf_fail(path, std::string(kDraco) + ": bufferView " + std::to_string(view) + " reaches beyond its buffer");
  draco::DecoderBuffer in;
  in.Init(reinterpret_cast<const char*>(file.model.buffers[v.buffer].data.data() + v.byteOffset), v.byteLength);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&in);
  if (!decoded.ok()) gltf_fail(path, std::string("Draco data does not decode: ") + decoded.status().error_msg());
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  const size_t points = mesh->num_points();
  for (const auto& [name, accessor] : prim.attributes) {
    const tinygltf::Value& uid = attrs.Get(name);
    if (!uid.IsInt()) gltf_fail(path, std::string(kDraco) + ": attribute " + name + " is not in the Draco data");
    const draco::PointAttribute* a = mesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(uid.GetNumberAsInt()));
    if (!a) gltf_fail(path, std::string(kDraco) + ": the Draco data has no attribute " + std::to_string(uid.GetNumberAsInt()));
    if (accessor < 0 || accessor >= static_cast<int>(file.model.accessors.size()))
      gltf_fail(path, "attribute " + name + ": accessor " + std::to_string(accessor) + " does not exist");
    const tinygltf::Accessor& acc = file.model.accessors[accessor];
    const int n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type));
    const int csize = component_size(acc.componentType);
    if (n <= 0 || csize == 0) gltf_fail(path, "attribute " + name + ": unknown accessor type");
    GltfFile::Decoded d;
    d.accessor = accessor;
    d.bytes.resize(points * n * csize);
    std::vector<double> value(n);
    for (size_t i = 0; i < points; ++i) {
      const draco::AttributeValueIndex avi = a->mapped_index(draco::PointIndex(static_cast<std::uint32_t>(i)));
      if (!a->ConvertValue<double>(avi, static_cast<std::int8_t>(n), value.data()))
        gltf_fail(path, "attribute " + name + ": Draco values do not convert to the accessor's type");
      // A normalized integer attribute converts to [0, 1] or [-1, 1] (ConvertComponentValue): scaled back.
      const bool integer = acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && acc.componentType != TINYGLTF_COMPONENT_TYPE_DOUBLE;
      for (int k = 0; k < n; ++k)
        write_component(d.bytes.data() + (i * n + k) * csize, acc.componentType, integer && a->normalized(), value[k]);
    }
    file.decoded.push_back(std::move(d));
  }
  if (prim.indices >= 0) {
    if (prim.indices >= static_cast<int>(file.model.accessors.size())) gltf_fail(path, "indices: accessor does not exist");
    const tinygltf::Accessor& acc = file.model.accessors[prim.indices];
    const int csize = component_size(acc.componentType);
    GltfFile::Decoded d;
    d.accessor = prim.indices;
    d.bytes.resize(mesh->num_faces() * 3 * static_cast<size_t>(csize));
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
      for (int k = 0; k < 3; ++k)
        write_component(d.bytes.data() + (f.value() * 3 + k) * csize, acc.componentType, false, mesh->face(f)[k].value());
    file.decoded.push_back(std::move(d));
  }
}

// The triangles of a primitive (its index list, or 0..n-1 without one), checked against the vertex count.
std::vector<Tri> triangles_of(GltfFile& file, const tinygltf::Primitive& prim, long long vertices) {
  std::vector<long long> index;
  if (prim.indices >= 0) {
    const Elements e = elements_of(file.model, prim.indices, file, "indices");
    if (e.components != 1 || e.type == TINYGLTF_COMPONENT_TYPE_FLOAT)
      gltf_fail(file.path, "indices: not a scalar integer accessor");
    index.resize(e.count);
    for (size_t i = 0; i < e.count; ++i) index[i] = static_cast<long long>(read_component(e.base + i * e.stride, e.type, false));
  } else {
    index.resize(vertices);
    for (long long i = 0; i < vertices; ++i) index[i] = i;
  }
  if (index.size() % 3 != 0)
    gltf_fail(file.path, "a triangle primitive has " + std::to_string(index.size()) + " indices, not a multiple of 3");
  std::vector<Tri> faces(index.size() / 3);
  for (size_t i = 0; i < index.size(); ++i) {
    if (index[i] < 0 || index[i] >= vertices)
      gltf_fail(file.path, "index " + std::to_string(index[i]) + " out of range (" + std::to_string(vertices) + " vertices)");
    faces[i / 3][i % 3] = static_cast<int>(index[i]);
  }
  return faces;
}

std::vector<Vec3> positions_of(GltfFile& file, const tinygltf::Primitive& prim) {
  const auto it = prim.attributes.find("POSITION");
  if (it == prim.attributes.end()) gltf_fail(file.path, "the primitive has no POSITION attribute");
  const Elements e = elements_of(file.model, it->second, file, "POSITION");
  if (e.components != 3) gltf_fail(file.path, "POSITION is not a VEC3 accessor");
  const int csize = component_size(e.type);
  std::vector<Vec3> p(e.count);
  for (size_t i = 0; i < e.count; ++i) {
    const unsigned char* q = e.base + i * e.stride;
    p[i] = {read_component(q, e.type, e.normalized), read_component(q + csize, e.type, e.normalized),
            read_component(q + 2 * csize, e.type, e.normalized)};
  }
  return p;
}

// tinygltf decodes every image by default (and fails on formats stb cannot read): hwm keeps image bytes
// as they are, so the loader only says yes.
bool keep_image_bytes(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}
// ... and the writer never re-encodes one: the image keeps its uri or bufferView.
bool never_write_image(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) {
  return false;
}

std::string first_line(const std::string& s) {
  const size_t n = s.find('\n');
  return n == std::string::npos ? s : s.substr(0, n);
}

// Loads the model of `data` (every buffer and image), without choosing a primitive.
std::shared_ptr<GltfFile> load(std::string_view data, const std::string& path) {
  auto file = std::make_shared<GltfFile>();
  file->path = path;
  file->folder = std::filesystem::path(path).parent_path().string();
  file->binary = lower_extension(path) == ".glb" || (data.size() >= 4 && data.substr(0, 4) == "glTF");
  if (file->binary) {
    std::uint32_t json_length = 0;
    if (data.size() < 20) gltf_fail(path, "not a glTF binary file (shorter than its header)");
    std::memcpy(&json_length, data.data() + 12, 4);
    if (json_length > data.size() - 20) gltf_fail(path, "not a glTF binary file (its JSON chunk reaches beyond the file)");
    file->json_text.assign(data.substr(20, json_length));
  } else {
    file->json_text.assign(data);
  }
  // tinygltf 2.7 refuses a primitive whose indices accessor has no bufferView, which is how every Draco
  // primitive's is written: tinygltf is given a copy of the JSON in which such an accessor names the Draco
  // bufferView, and the model is set back to the file's JSON after loading.
  std::string patched;
  std::vector<int> viewless;  // index accessors given a bufferView for tinygltf
  try {
    ojson j = ojson::parse(file->json_text);
    if (j.contains("meshes") && j["meshes"].is_array() && j.contains("accessors") && j["accessors"].is_array())
      for (ojson& m : j["meshes"])
        if (m.is_object() && m.contains("primitives") && m["primitives"].is_array())
          for (ojson& p : m["primitives"]) {
            if (!p.is_object() || !p.contains("indices") || !p["indices"].is_number_integer()) continue;
            if (!p.contains("extensions") || !p["extensions"].is_object() || !p["extensions"].contains(kDraco)) continue;
            const ojson& ext = p["extensions"][kDraco];
            const long long idx = p["indices"].get<long long>();
            if (!ext.is_object() || !ext.contains("bufferView") || idx < 0 || idx >= static_cast<long long>(j["accessors"].size())) continue;
            ojson& a = j["accessors"][idx];
            if (a.is_object() && !a.contains("bufferView")) {
              a["bufferView"] = ext["bufferView"];
              viewless.push_back(static_cast<int>(idx));
            }
          }
    if (!viewless.empty()) {
      std::string js = j.dump();
      if (file->binary) {
        while (js.size() % 4) js += ' ';
        std::uint32_t json_length = 0;
        std::memcpy(&json_length, data.data() + 12, 4);
        const std::string_view rest = data.substr(20 + json_length);
        const std::uint32_t version = 2, total = static_cast<std::uint32_t>(20 + js.size() + rest.size()),
                            jl = static_cast<std::uint32_t>(js.size()), jt = 0x4E4F534A;
        patched = "glTF";
        for (std::uint32_t v : {version, total, jl, jt}) patched.append(reinterpret_cast<const char*>(&v), 4);
        patched += js;
        patched.append(rest);
      } else {
        patched = js;
      }
      data = patched;
    }
  } catch (const nlohmann::json::exception&) {
    // tinygltf says what is wrong with the JSON below
  }
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_bytes, nullptr);
  std::string err, warn;
  bool ok = false;
  try {
    ok = file->binary
             ? loader.LoadBinaryFromMemory(&file->model, &err, &warn, reinterpret_cast<const unsigned char*>(data.data()),
                                           static_cast<unsigned int>(data.size()), file->folder)
             : loader.LoadASCIIFromString(&file->model, &err, &warn, data.data(), static_cast<unsigned int>(data.size()),
                                          file->folder);
  } catch (const std::exception& e) {
    gltf_fail(path, std::string("not a readable glTF file: ") + e.what());
  }
  if (!ok) gltf_fail(path, "not a readable glTF file: " + first_line(err.empty() ? warn : err));
  for (int a : viewless) {
    const int view = file->model.accessors[a].bufferView;
    file->model.accessors[a].bufferView = -1;
    if (view >= 0 && view < static_cast<int>(file->model.bufferViews.size())) file->model.bufferViews[view].target = 0;
  }
  return file;
}

GltfPrimitiveInfo describe(const GltfFile& file, int m, int p) {
  const tinygltf::Mesh& mesh = file.model.meshes[m];
  const tinygltf::Primitive& prim = mesh.primitives[p];
  GltfPrimitiveInfo info;
  info.mesh = m;
  info.primitive = p;
  info.mesh_name = mesh.name;
  info.mode = mode_of(prim);
  for (const auto& [name, accessor] : prim.attributes) {
    info.attributes.push_back(name);
    if (name == "POSITION" && accessor >= 0 && accessor < static_cast<int>(file.model.accessors.size())) {
      info.vertices = static_cast<long long>(file.model.accessors[accessor].count);
      info.position_type = component_name(file.model.accessors[accessor].componentType);
      if (file.model.accessors[accessor].normalized) info.position_type += " normalized";
    }
  }
  info.material = prim.material;
  if (prim.material >= 0 && prim.material < static_cast<int>(file.model.materials.size()))
    info.material_name = file.model.materials[prim.material].name;
  info.draco = has_draco(prim);
  if (prim.indices >= 0 && prim.indices < static_cast<int>(file.model.accessors.size()))
    info.triangles = info.mode == TINYGLTF_MODE_TRIANGLES ? static_cast<long long>(file.model.accessors[prim.indices].count) / 3 : 0;
  else if (info.mode == TINYGLTF_MODE_TRIANGLES)
    info.triangles = info.vertices / 3;
  return info;
}

// Reads `parts` of `file` into `out` (their file vertices one after the other) and makes them the file's chosen ones.
void read_parts(GltfFile& file, const std::vector<std::pair<int, int>>& parts, Mesh& out) {
  file.decoded.clear();
  out.points.clear();
  out.faces.clear();
  out.colors.clear();
  file.offsets.clear();
  for (const auto& [m, p] : parts) {
    const tinygltf::Primitive& prim = file.model.meshes[m].primitives[p];
    if (mode_of(prim) != TINYGLTF_MODE_TRIANGLES)
      gltf_fail(file.path, "mesh " + std::to_string(m) + " primitive " + std::to_string(p) +
                               " is not made of triangles (glTF mode " + std::to_string(mode_of(prim)) + "); hwm marks triangle primitives");
    const auto pos = prim.attributes.find("POSITION");
    if (pos != prim.attributes.end() && pos->second >= 0 && pos->second < static_cast<int>(file.model.accessors.size()) &&
        static_cast<long long>(file.model.accessors[pos->second].count + out.points.size()) > file.max_vertices)
      gltf_fail(file.path, std::to_string(file.model.accessors[pos->second].count + out.points.size()) +
                               " vertices is over the limit of " + std::to_string(file.max_vertices) + " (--max-vertices)");
    if (has_draco(prim)) decode_draco(file, prim);
    const std::vector<Vec3> points = positions_of(file, prim);
    const int offset = static_cast<int>(out.points.size());
    file.offsets.push_back(offset);
    for (Tri t : triangles_of(file, prim, static_cast<long long>(points.size()))) {
      for (int& v : t) v += offset;
      out.faces.push_back(t);
    }
    out.points.insert(out.points.end(), points.begin(), points.end());
  }
  file.offsets.push_back(static_cast<long long>(out.points.size()));
  file.parts = parts;
  file.mesh = parts[0].first;
  file.primitive = parts[0].second;
  file.vertices = static_cast<long long>(out.points.size());
}

void read_primitive(GltfFile& file, int m, int p, Mesh& out) { read_parts(file, {{m, p}}, out); }

// Whether each mesh is only ever placed without a transform: every node that names it, and every node above
// those, has no matrix, translation, rotation or scale other than the identity's.
std::vector<char> untransformed_meshes(const tinygltf::Model& model) {
  const size_t n = model.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i)
    for (int c : model.nodes[i].children)
      if (c >= 0 && c < static_cast<int>(n)) parent[c] = static_cast<int>(i);
  const auto identity = [&](const tinygltf::Node& node) {
    const auto all_equal = [](const std::vector<double>& v, std::initializer_list<double> id) {
      return v.empty() || std::equal(v.begin(), v.end(), id.begin(), id.end());
    };
    return all_equal(node.matrix, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}) && all_equal(node.translation, {0, 0, 0}) &&
           all_equal(node.rotation, {0, 0, 0, 1}) && all_equal(node.scale, {1, 1, 1});
  };
  std::vector<char> placed(model.meshes.size(), 1);
  for (size_t i = 0; i < n; ++i) {
    const int m = model.nodes[i].mesh;
    if (m < 0 || m >= static_cast<int>(placed.size())) continue;
    int depth = 0;
    for (int k = static_cast<int>(i); k >= 0 && depth < static_cast<int>(n); k = parent[k], ++depth)
      if (!identity(model.nodes[k])) placed[m] = 0;
  }
  return placed;
}

}  // namespace

Mesh read_gltf(std::string_view data, const std::string& path, const ReadOptions& options) {
  std::shared_ptr<GltfFile> file = load(data, path);
  file->max_vertices = options.max_vertices;
  std::vector<GltfPrimitiveInfo> all;
  for (int m = 0; m < static_cast<int>(file->model.meshes.size()); ++m)
    for (int p = 0; p < static_cast<int>(file->model.meshes[m].primitives.size()); ++p) all.push_back(describe(*file, m, p));
  if (all.empty()) gltf_fail(path, "the glTF file holds no mesh");
  Mesh mesh;
  int chosen = options.primitive;
  if (chosen >= static_cast<int>(all.size()))
    gltf_fail(path, "--primitive " + std::to_string(chosen) + ": the file has " + std::to_string(all.size()) +
                        " primitives (0 to " + std::to_string(all.size() - 1) + "; hwm info lists them)");
  std::vector<int> chosen_parts;  // indices into `all`
  if (chosen >= 0) chosen_parts = {chosen};
  if (chosen < 0) {
    // The candidates: every triangle primitive, and every mesh's triangle primitives together (an exporter
    // splits a model by material), largest first; the first semiregular one is read, else the largest primitive.
    std::vector<std::vector<int>> candidates;
    std::map<int, std::vector<int>> of_mesh;
    for (int i = 0; i < static_cast<int>(all.size()); ++i)
      if (all[i].mode == TINYGLTF_MODE_TRIANGLES && all[i].triangles > 0) {
        candidates.push_back({i});
        of_mesh[all[i].mesh].push_back(i);
      }
    if (candidates.empty()) gltf_fail(path, "the glTF file holds no triangle primitive");
    const auto size = [&](const std::vector<int>& c) {
      long long n = 0;
      for (int i : c) n += all[i].vertices;
      return n;
    };
    std::stable_sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) { return size(a) > size(b); });
    chosen_parts = candidates[0];
    for (const auto& [m, parts] : of_mesh)
      if (parts.size() > 1) candidates.push_back(parts);
    // Every triangle primitive of the scene together, when the meshes holding them are all placed without a
    // transform (an exporter that writes one mesh per material, as assimp does): their coordinates are then
    // in one frame.
    const std::vector<char> placed = untransformed_meshes(file->model);
    std::vector<int> scene;
    for (const auto& [m, parts] : of_mesh)
      if (m < static_cast<int>(placed.size()) && placed[m]) scene.insert(scene.end(), parts.begin(), parts.end());
    if (of_mesh.size() > 1 && scene.size() > 1 && std::all_of(of_mesh.begin(), of_mesh.end(), [&](const auto& e) {
          return e.first < static_cast<int>(placed.size()) && placed[e.first];
        }))
      candidates.push_back(scene);
    std::stable_sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) { return size(a) > size(b); });
    if (options.primitive_filter && candidates.size() > 1) {
      for (const std::vector<int>& c : candidates) {
        Mesh candidate;
        try {
          std::vector<std::pair<int, int>> parts;
          for (int i : c) parts.emplace_back(all[i].mesh, all[i].primitive);
          read_parts(*file, parts, candidate);
          ReadOptions w;
          w.weld = options.weld;
          w.weld_tolerance = options.weld_tolerance;
          weld_mesh(candidate, w);
          if (options.primitive_filter(candidate)) {
            chosen_parts = c;
            break;
          }
        } catch (const Error&) {
        }
      }
    }
    chosen = chosen_parts[0];
  }
  if (options.report) {
    options.report->format = file->binary ? "glTF binary (GLB)" : "glTF";
    for (GltfPrimitiveInfo& info : all) {
      if (info.mode != TINYGLTF_MODE_TRIANGLES) continue;
      if (std::find(chosen_parts.begin(), chosen_parts.end(), static_cast<int>(&info - all.data())) != chosen_parts.end()) continue;
      try {  // the distinct positions of every other triangle primitive, and whether it is semiregular, for hwm info
        Mesh other;
        read_primitive(*file, info.mesh, info.primitive, other);
        ReadOptions w;
        w.weld = options.weld;
        w.weld_tolerance = options.weld_tolerance;
        weld_mesh(other, w);
        info.positions = other.num_vertices();
        if (options.primitive_filter) info.semiregular = options.primitive_filter(other) ? 1 : 0;
      } catch (const Error&) {
      }
    }
  }
  std::vector<std::pair<int, int>> parts;
  for (int i : chosen_parts) parts.emplace_back(all[i].mesh, all[i].primitive);
  read_parts(*file, parts, mesh);
  if (options.report) {
    options.report->primitives = all;
    options.report->primitive_read = chosen;
    options.report->primitives_read = chosen_parts;
  }
  if (options.capture) {
    options.capture->gltf = file;
    const tinygltf::Primitive& prim = file->model.meshes[file->mesh].primitives[file->primitive];
    for (const auto& [name, accessor] : prim.attributes)
      if (name != "POSITION") options.capture->extras.push_back("attribute " + name);
    if (!file->model.materials.empty()) options.capture->extras.push_back(std::to_string(file->model.materials.size()) + " materials");
    if (!file->model.images.empty()) options.capture->extras.push_back(std::to_string(file->model.images.size()) + " images");
    if (all.size() > chosen_parts.size())
      options.capture->extras.push_back(std::to_string(all.size() - chosen_parts.size()) + " other primitives");
    if (!file->model.animations.empty()) options.capture->extras.push_back("animations");
    if (!file->model.skins.empty()) options.capture->extras.push_back("skins");
  }
  return mesh;
}

namespace {

// Appends `bytes` to buffer `b` at a 4-byte boundary; returns the new bufferView's index.
int append_view(tinygltf::Model& model, int b, const std::vector<unsigned char>& bytes, int target) {
  std::vector<unsigned char>& data = model.buffers[b].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView v;
  v.buffer = b;
  v.byteOffset = data.size();
  v.byteLength = bytes.size();
  v.target = target;
  data.insert(data.end(), bytes.begin(), bytes.end());
  model.bufferViews.push_back(v);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int binary_buffer(tinygltf::Model& model) {
  if (model.buffers.empty()) model.buffers.emplace_back();
  return 0;
}

void drop_extension_if_unused(tinygltf::Model& model, const std::string& name) {
  for (const tinygltf::Mesh& m : model.meshes)
    for (const tinygltf::Primitive& p : m.primitives)
      if (p.extensions.count(name)) return;
  for (std::vector<std::string>* list : {&model.extensionsUsed, &model.extensionsRequired})
    list->erase(std::remove(list->begin(), list->end(), name), list->end());
}

void add_extension(tinygltf::Model& model, const std::string& name) {
  for (std::vector<std::string>* list : {&model.extensionsUsed, &model.extensionsRequired})
    if (std::find(list->begin(), list->end(), name) == list->end()) list->push_back(name);
}

draco::DataType draco_type(int component) {
  switch (component) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return draco::DT_INT8;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return draco::DT_UINT8;
    case TINYGLTF_COMPONENT_TYPE_SHORT: return draco::DT_INT16;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return draco::DT_UINT16;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return draco::DT_UINT32;
    case TINYGLTF_COMPONENT_TYPE_INT: return draco::DT_INT32;
    default: return draco::DT_FLOAT32;
  }
}

draco::GeometryAttribute::Type draco_semantic(const std::string& name) {
  if (name == "POSITION") return draco::GeometryAttribute::POSITION;
  if (name == "NORMAL") return draco::GeometryAttribute::NORMAL;
  if (name.rfind("TEXCOORD_", 0) == 0) return draco::GeometryAttribute::TEX_COORD;
  if (name.rfind("COLOR_", 0) == 0) return draco::GeometryAttribute::COLOR;
  return draco::GeometryAttribute::GENERIC;
}

// Replaces the chosen primitive's data by one Draco bufferView (positions on `bits` bits, every other
// attribute without quantization, so that only the positions change), as KHR_draco_mesh_compression says.
void encode_draco(GltfFile& file, tinygltf::Primitive& prim, long long vertices, int bits) {
  tinygltf::Model& model = file.model;
  std::vector<Tri> faces = triangles_of(file, prim, vertices);
  draco::Mesh dm;
  dm.set_num_points(static_cast<std::uint32_t>(vertices));
  std::map<std::string, int> ids;
  for (const auto& [name, accessor] : prim.attributes) {
    const Elements e = elements_of(model, accessor, file, name);
    const int csize = component_size(e.type);
    draco::GeometryAttribute ga;
    ga.Init(draco_semantic(name), nullptr, static_cast<std::uint8_t>(e.components), draco_type(e.type), e.normalized,
            static_cast<std::int64_t>(csize) * e.components, 0);
    const int id = dm.AddAttribute(ga, true, static_cast<std::uint32_t>(e.count));
    draco::PointAttribute* pa = dm.attribute(id);
    for (size_t i = 0; i < e.count; ++i)
      pa->SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)), e.base + i * e.stride);
    ids[name] = id;
  }
  for (const Tri& t : faces)
    dm.AddFace({draco::PointIndex(static_cast<std::uint32_t>(t[0])), draco::PointIndex(static_cast<std::uint32_t>(t[1])),
                draco::PointIndex(static_cast<std::uint32_t>(t[2]))});
  // Copies of a position along UV seams become one Draco value, so that the seam stays closed after
  // quantization and the encoder sees the surface's connectivity.
  dm.DeduplicateAttributeValues();
  dm.DeduplicatePointIds();
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
  encoder.SetSpeedOptions(5, 5);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(dm, &buffer);
  if (!status.ok()) throw Error(file.path + ": Draco encoding failed: " + status.error_msg());
  // The accessors describe what a decoder yields: decode once to learn the counts and the bounds.
  draco::DecoderBuffer in;
  in.Init(buffer.data(), buffer.size());
  draco::Decoder decoder;
  auto back = decoder.DecodeMeshFromBuffer(&in);
  if (!back.ok()) throw Error(file.path + ": internal: hwm's Draco data does not decode: " + back.status().error_msg());
  const std::unique_ptr<draco::Mesh> decoded = std::move(back).value();
  const std::vector<unsigned char> bytes(buffer.data(), buffer.data() + buffer.size());
  const int view = append_view(model, binary_buffer(model), bytes, 0);
  tinygltf::Value::Object attributes;
  for (const auto& [name, accessor] : prim.attributes) {
    tinygltf::Accessor& a = model.accessors[accessor];
    const draco::PointAttribute* pa = decoded->attribute(ids[name]);
    attributes[name] = tinygltf::Value(static_cast<int>(pa->unique_id()));
    a.bufferView = -1;
    a.byteOffset = 0;
    a.count = decoded->num_points();
    if (name == "POSITION") {
      std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
      for (draco::PointIndex i(0); i < decoded->num_points(); ++i) {
        float v[3];
        pa->ConvertValue<float>(pa->mapped_index(i), 3, v);
        for (int k = 0; k < 3; ++k) lo[k] = std::min<double>(lo[k], v[k]), hi[k] = std::max<double>(hi[k], v[k]);
      }
      a.minValues = lo;
      a.maxValues = hi;
    }
  }
  if (prim.indices < 0) {
    tinygltf::Accessor idx;
    idx.type = TINYGLTF_TYPE_SCALAR;
    model.accessors.push_back(idx);
    prim.indices = static_cast<int>(model.accessors.size()) - 1;
  }
  tinygltf::Accessor& idx = model.accessors[prim.indices];
  idx.bufferView = -1;
  idx.byteOffset = 0;
  idx.count = static_cast<size_t>(decoded->num_faces()) * 3;
  idx.componentType = decoded->num_points() > 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  tinygltf::Value::Object ext;
  ext["bufferView"] = tinygltf::Value(view);
  ext["attributes"] = tinygltf::Value(attributes);
  prim.extensions[kDraco] = tinygltf::Value(ext);
  add_extension(model, kDraco);
}

bool glb_path(const std::string& out) { return lower_extension(out) == ".glb"; }

using Files = std::vector<std::pair<std::string, std::string>>;

std::string glb_bytes(const std::string& json_text, const std::vector<unsigned char>* bin) {
  std::string js = json_text;
  while (js.size() % 4) js += ' ';
  const size_t bin_size = bin ? (bin->size() + 3) / 4 * 4 : 0;
  const std::uint32_t version = 2, total = static_cast<std::uint32_t>(12 + 8 + js.size() + (bin ? 8 + bin_size : 0)),
                      jl = static_cast<std::uint32_t>(js.size()), jt = 0x4E4F534A, bl = static_cast<std::uint32_t>(bin_size),
                      bt = 0x004E4942;
  std::string out = "glTF";
  for (std::uint32_t v : {version, total, jl, jt}) out.append(reinterpret_cast<const char*>(&v), 4);
  out += js;
  if (bin) {
    for (std::uint32_t v : {bl, bt}) out.append(reinterpret_cast<const char*>(&v), 4);
    out.append(bin->begin(), bin->end());
    out.append(bin_size - bin->size(), '\0');
  }
  return out;
}

std::string type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "SCALAR";
  }
}

ojson json_of(const tinygltf::Value& v) {
  if (v.IsInt()) return v.GetNumberAsInt();
  if (v.IsNumber()) return v.GetNumberAsDouble();
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsString()) return v.Get<std::string>();
  if (v.IsArray()) {
    ojson a = ojson::array();
    for (size_t i = 0; i < v.ArrayLen(); ++i) a.push_back(json_of(v.Get(static_cast<int>(i))));
    return a;
  }
  if (v.IsObject()) {
    ojson o = ojson::object();
    for (const std::string& k : v.Keys()) o[k] = json_of(v.Get(k));
    return o;
  }
  return nullptr;
}

void set_or_erase(ojson& o, const char* key, int value, int absent) {
  if (value == absent) o.erase(key);
  else o[key] = value;
}

// The files of `model` (the file's model after the writing changed it) for `out`, `out` last: the file's
// own JSON with only what the writing changed replaced (the chosen primitive's accessors, its Draco
// extension, new bufferViews, the buffers' lengths and places), so that every other property keeps its
// value, its key order and any property tinygltf does not know. A .glb holds buffer 0 in its BIN chunk;
// every other buffer, and all of a .gltf's, goes to a .bin file beside the output named after it (a data:
// URI buffer stays embedded); external images are copied beside the output when it goes to another folder.
// The extensions known not to name a bufferView from a place compact() does not renumber.
bool compactable(const ojson& j) {
  if (!j.contains("extensionsUsed")) return true;
  for (const ojson& e : j["extensionsUsed"]) {
    const std::string name = e.is_string() ? e.get<std::string>() : std::string();
    if (name != kDraco && name != "KHR_mesh_quantization" && name != "KHR_texture_transform" && name != "KHR_lights_punctual" &&
        name != "KHR_texture_basisu" && name != "EXT_texture_webp" && name != "KHR_materials_variants" &&
        name.rfind("KHR_materials_", 0) != 0)
      return false;
  }
  return true;
}

// Drops the bufferViews nothing names any more (the attributes that Draco now holds) and the bytes only they
// held: the views left are renumbered (in accessors, sparse accessors, images and Draco extensions) and their
// bytes copied, in order, into new buffers. Returns the bytes saved.
size_t compact(ojson& j, std::vector<std::vector<unsigned char>>& buffers) {
  if (!j.contains("bufferViews")) return 0;
  ojson& views = j["bufferViews"];
  std::vector<char> used(views.size(), 0);
  std::vector<ojson*> refs;  // every JSON value naming a bufferView
  const auto note = [&](ojson& o, const char* key) {
    if (o.is_object() && o.contains(key) && o[key].is_number_integer()) {
      const long long v = o[key].get<long long>();
      if (v >= 0 && v < static_cast<long long>(views.size())) used[v] = 1;
      refs.push_back(&o[key]);
    }
  };
  if (j.contains("accessors"))
    for (ojson& a : j["accessors"]) {
      note(a, "bufferView");
      if (a.contains("sparse") && a["sparse"].is_object()) {
        if (a["sparse"].contains("indices")) note(a["sparse"]["indices"], "bufferView");
        if (a["sparse"].contains("values")) note(a["sparse"]["values"], "bufferView");
      }
    }
  if (j.contains("images"))
    for (ojson& im : j["images"]) note(im, "bufferView");
  if (j.contains("meshes"))
    for (ojson& m : j["meshes"])
      if (m.contains("primitives"))
        for (ojson& p : m["primitives"])
          if (p.contains("extensions") && p["extensions"].contains(kDraco)) note(p["extensions"][kDraco], "bufferView");
  std::vector<long long> renumber(views.size(), -1);
  std::vector<std::vector<unsigned char>> fresh(buffers.size());
  ojson kept = ojson::array();
  size_t before = 0, after = 0;
  for (const auto& b : buffers) before += b.size();
  for (size_t i = 0; i < views.size(); ++i) {
    if (!used[i]) continue;
    ojson v = views[i];
    const size_t b = v.value("buffer", 0), offset = v.value("byteOffset", 0), length = v.value("byteLength", 0);
    if (b >= buffers.size() || offset + length > buffers[b].size()) return 0;  // leave a file we do not understand as it is
    std::vector<unsigned char>& out = fresh[b];
    while (out.size() % 4) out.push_back(0);
    v["byteOffset"] = out.size();
    out.insert(out.end(), buffers[b].begin() + offset, buffers[b].begin() + offset + length);
    renumber[i] = static_cast<long long>(kept.size());
    kept.push_back(v);
  }
  for (ojson* r : refs) *r = renumber[r->get<long long>()];
  views = kept;
  buffers = std::move(fresh);
  for (const auto& b : buffers) after += b.size();
  return before - after;
}

Files patched_files(const GltfFile& src, const tinygltf::Model& model_in, const std::string& out, bool compress,
                    std::vector<std::string>* notes, const std::vector<std::pair<int, int>>& removed = {}) {
  ojson j = ojson::parse(src.json_text);
  tinygltf::Model model = model_in;
  const tinygltf::Model& was = src.model;
  ojson& accessors = j["accessors"];
  for (size_t i = 0; i < model.accessors.size(); ++i) {
    const tinygltf::Accessor& a = model.accessors[i];
    if (i >= was.accessors.size()) {
      ojson n = ojson::object();
      if (a.bufferView >= 0) n["bufferView"] = a.bufferView;
      n["componentType"] = a.componentType;
      if (a.normalized) n["normalized"] = true;
      n["count"] = a.count;
      n["type"] = type_name(a.type);
      if (!a.minValues.empty()) n["min"] = a.minValues;
      if (!a.maxValues.empty()) n["max"] = a.maxValues;
      accessors.push_back(n);
      continue;
    }
    const tinygltf::Accessor& w = was.accessors[i];
    ojson& ja = accessors[i];
    if (a.bufferView != w.bufferView) set_or_erase(ja, "bufferView", a.bufferView, -1);
    if (a.byteOffset != w.byteOffset) set_or_erase(ja, "byteOffset", static_cast<int>(a.byteOffset), 0);
    if (a.count != w.count) ja["count"] = a.count;
    if (a.componentType != w.componentType) ja["componentType"] = a.componentType;
    if (a.minValues != w.minValues) ja["min"] = a.minValues;
    if (a.maxValues != w.maxValues) ja["max"] = a.maxValues;
  }
  if (model.bufferViews.size() > was.bufferViews.size() && !j.contains("bufferViews")) j["bufferViews"] = ojson::array();
  for (size_t i = was.bufferViews.size(); i < model.bufferViews.size(); ++i) {
    const tinygltf::BufferView& v = model.bufferViews[i];
    ojson n = {{"buffer", v.buffer}, {"byteOffset", v.byteOffset}, {"byteLength", v.byteLength}};
    if (v.target > 0) n["target"] = v.target;
    j["bufferViews"].push_back(n);
  }
  for (const auto& [m, p] : src.parts) {
    if (std::find(removed.begin(), removed.end(), std::make_pair(m, p)) != removed.end()) continue;
    const tinygltf::Primitive& prim = model.meshes[m].primitives[p];
    const tinygltf::Primitive& old_prim = was.meshes[m].primitives[p];
    ojson& jp = j["meshes"][m]["primitives"][p];
    if (prim.indices != old_prim.indices) jp["indices"] = prim.indices;
    if (prim.attributes != old_prim.attributes) {
      for (auto it = jp["attributes"].begin(); it != jp["attributes"].end();)
        it = prim.attributes.count(it.key()) ? std::next(it) : jp["attributes"].erase(it);
      for (const auto& [name, accessor] : prim.attributes) jp["attributes"][name] = accessor;
    }
    if (prim.targets.empty() && !old_prim.targets.empty()) jp.erase("targets");
    if (prim.material != old_prim.material) jp["material"] = prim.material;
    if (has_draco(prim)) {
      jp["extensions"][kDraco] = json_of(prim.extensions.at(kDraco));
    } else if (jp.contains("extensions") && jp["extensions"].contains(kDraco)) {
      jp["extensions"].erase(kDraco);
      if (jp["extensions"].empty()) jp.erase("extensions");
    }
  }
  // A remesh of several parts is one primitive: the others are removed from their mesh (from the last).
  std::vector<std::pair<int, int>> gone = removed;
  std::sort(gone.rbegin(), gone.rend());
  for (const auto& [m, p] : gone) j["meshes"][m]["primitives"].erase(static_cast<size_t>(p));
  for (const auto& [key, now, before] : {std::tuple{"extensionsUsed", &model.extensionsUsed, &was.extensionsUsed},
                                         std::tuple{"extensionsRequired", &model.extensionsRequired, &was.extensionsRequired}})
    if (*now != *before) {
      if (now->empty()) j.erase(key);
      else j[key] = *now;
    }
  if (compress) {
    std::vector<std::vector<unsigned char>> buffers;
    for (const tinygltf::Buffer& b : model.buffers) buffers.push_back(b.data);
    if (compactable(j)) {
      const size_t saved = compact(j, buffers);
      for (size_t i = 0; i < buffers.size(); ++i) model.buffers[i].data = std::move(buffers[i]);
      if (notes && saved) notes->push_back("the bytes no part of the file names any more were dropped (" + std::to_string(saved) + " bytes)");
    } else if (notes) {
      notes->push_back("an extension of the file may name bufferViews: the uncompressed attribute bytes are left in the buffer");
    }
  }
  const bool glb = glb_path(out);
  const std::filesystem::path out_folder = std::filesystem::path(out).parent_path();
  const std::string stem = std::filesystem::path(out).stem().string();
  Files files;
  // The input's own files (its .gltf, external buffers and images) are never written over: an output name
  // that is one of them takes a suffix (b.gltf beside an a.gltf whose buffer is b.bin writes b_1.bin).
  std::vector<std::string> inputs{src.path};
  for (const tinygltf::Buffer& b : was.buffers)
    if (!b.uri.empty() && b.uri.rfind("data:", 0) != 0) inputs.push_back((std::filesystem::path(src.folder) / b.uri).string());
  for (const tinygltf::Image& im : was.images)
    if (!im.uri.empty() && im.uri.rfind("data:", 0) != 0) inputs.push_back((std::filesystem::path(src.folder) / im.uri).string());
  const auto is_input = [&](const std::filesystem::path& p) {
    for (const std::string& in : inputs)
      if (same_file(p.string(), in)) return true;
    return false;
  };
  std::vector<std::string> taken;  // names given to this output's files so far
  const auto free_name = [&](const std::string& base, const std::string& ext) {
    std::string name = base + ext;
    for (int k = 1; is_input(out_folder / name) || std::find(taken.begin(), taken.end(), name) != taken.end(); ++k)
      name = base + "_" + std::to_string(k) + ext;
    taken.push_back(name);
    return name;
  };
  const std::vector<unsigned char>* bin = nullptr;
  for (size_t i = 0; i < model.buffers.size(); ++i) {
    const tinygltf::Buffer& b = model.buffers[i];
    ojson& jb = j["buffers"][i];
    jb["byteLength"] = b.data.size();
    const bool data_uri = i < was.buffers.size() && was.buffers[i].uri.rfind("data:", 0) == 0;
    if (glb && i == 0) {
      jb.erase("uri");
      bin = &b.data;
    } else if (data_uri) {
      if (b.data != was.buffers[i].data)
        jb["uri"] = "data:application/octet-stream;base64," +
                    tinygltf::base64_encode(b.data.data(), static_cast<unsigned int>(b.data.size()));
    } else {
      const std::string uri = free_name(stem + (i == 0 ? "" : "_" + std::to_string(i)), ".bin");
      jb["uri"] = uri;
      files.emplace_back((out_folder / uri).string(), std::string(b.data.begin(), b.data.end()));
    }
  }
  // External images keep their relative name beside the output: copied there when it goes to another
  // folder; where that name holds another file, the copy takes a name of its own (said in a note).
  std::error_code ec;
  for (size_t i = 0; i < model.images.size(); ++i) {
    const tinygltf::Image& im = model.images[i];
    if (im.uri.empty() || im.uri.rfind("data:", 0) == 0) continue;
    const std::filesystem::path from = std::filesystem::path(src.folder) / im.uri, to = out_folder / im.uri;
    if (!std::filesystem::exists(from, ec) || same_file(from.string(), to.string())) continue;
    const std::string bytes = read_file(from.string());
    if (std::filesystem::exists(to, ec)) {
      if (read_file(to.string()) == bytes) continue;  // the same image is already there
      const std::filesystem::path rel(im.uri);
      const std::string uri = (rel.parent_path() / free_name(stem + "_" + rel.stem().string(), rel.extension().string())).string();
      j["images"][i]["uri"] = uri;
      if (notes) notes->push_back(to.string() + " holds another image: this output's copy of " + im.uri + " is " + uri);
      files.emplace_back((out_folder / uri).string(), bytes);
      continue;
    }
    files.emplace_back(to.string(), bytes);
  }
  files.emplace_back(out, glb ? glb_bytes(j.dump(), bin) : j.dump(2) + "\n");
  return files;
}

// A model built from nothing (format_plain_gltf) serialized by tinygltf, its buffer embedded or in the BIN chunk.
std::string serialized(const tinygltf::Model& model, bool glb) {
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(never_write_image, nullptr);
  std::ostringstream text;
  if (!writer.WriteGltfSceneToStream(&model, text, !glb, glb)) throw Error("tinygltf could not write the model");
  return text.str();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> format_gltf(const GltfFile& source, std::span<const Vec3> all_points,
                                                             const std::string& out, const GltfWriteOptions& options,
                                                             std::vector<std::string>* notes) {
  GltfFile file = source;
  if (static_cast<long long>(all_points.size()) != file.vertices)
    throw Error(out + ": internal: " + std::to_string(all_points.size()) + " points for " + std::to_string(file.vertices) + " vertices");
  if (options.draco_bits > 30) throw ParameterError("--draco-bits must be between 1 and 30");
  // A Draco part's decoded data goes into buffer 0, each attribute in a bufferView of its own.
  bool was_draco = false;
  if (!file.decoded.empty()) {
    const int b = binary_buffer(file.model);
    for (const GltfFile::Decoded& d : file.decoded) {
      bool is_index = false;
      for (const auto& [m, p] : file.parts) is_index = is_index || d.accessor == file.model.meshes[m].primitives[p].indices;
      const int view = append_view(file.model, b, d.bytes, is_index ? TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER : TINYGLTF_TARGET_ARRAY_BUFFER);
      file.model.accessors[d.accessor].bufferView = view;
      file.model.accessors[d.accessor].byteOffset = 0;
    }
    file.decoded.clear();
    for (const auto& [m, p] : file.parts) {
      was_draco = was_draco || has_draco(file.model.meshes[m].primitives[p]);
      file.model.meshes[m].primitives[p].extensions.erase(kDraco);
    }
    drop_extension_if_unused(file.model, kDraco);
    if (notes && was_draco && options.draco_bits <= 0)
      notes->push_back("the Draco primitive is written uncompressed (--draco-bits N compresses it again)");
  }
  double rounding = 0;
  std::string rounded_type;
  bool normals_missing = false;
  for (size_t part = 0; part < file.parts.size(); ++part) {
    tinygltf::Primitive& prim = file.model.meshes[file.parts[part].first].primitives[file.parts[part].second];
    const long long offset = file.offsets[part], count = file.offsets[part + 1] - offset;
    const std::span<const Vec3> points = all_points.subspan(static_cast<size_t>(offset), static_cast<size_t>(count));
    const int position = prim.attributes.at("POSITION");
    const Elements e = elements_of(file.model, position, file, "POSITION");
    const int csize = component_size(e.type);
    std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < e.count; ++i) {
      unsigned char* q = e.base + i * e.stride;
      const double in[3] = {points[i].x, points[i].y, points[i].z};
      for (int k = 0; k < 3; ++k) {
        const double stored = write_component(q + k * csize, e.type, e.normalized, in[k]);
        rounding = std::max(rounding, std::abs(stored - in[k]));
        lo[k] = std::min(lo[k], stored);
        hi[k] = std::max(hi[k], stored);
      }
    }
    tinygltf::Accessor& pa = file.model.accessors[position];
    if (e.count > 0) {
      pa.minValues = lo;
      pa.maxValues = hi;
    }
    if (e.type != TINYGLTF_COMPONENT_TYPE_FLOAT && e.type != TINYGLTF_COMPONENT_TYPE_DOUBLE)
      rounded_type = component_name(e.type) + (e.normalized ? " normalized" : "");
    if (options.recompute_normals) {
      const auto nit = prim.attributes.find("NORMAL");
      if (nit == prim.attributes.end()) {
        normals_missing = true;
      } else {
        const Elements ne = elements_of(file.model, nit->second, file, "NORMAL");
        if (ne.components != 3 || ne.type != TINYGLTF_COMPONENT_TYPE_FLOAT)
          throw Error(out + ": --recompute-normals: NORMAL is not a float32 VEC3 accessor");
        // Copies of a vertex with the same old position and normal are one shading vertex (a UV seam's
        // copies); copies with another normal stay apart (a hard edge).
        GltfFile& was = const_cast<GltfFile&>(source);  // elements_of only reads here
        const std::vector<Vec3> old_positions =
            positions_of(was, was.model.meshes[file.parts[part].first].primitives[file.parts[part].second]);
        const std::vector<Tri> faces = triangles_of(file, prim, count);
        std::map<std::array<std::uint32_t, 6>, int> group_of;
        std::vector<int> group(ne.count);
        for (size_t i = 0; i < ne.count; ++i) {
          std::array<std::uint32_t, 6> key{};
          const float p[3] = {static_cast<float>(old_positions[i].x), static_cast<float>(old_positions[i].y),
                              static_cast<float>(old_positions[i].z)};
          std::memcpy(key.data(), p, 12);
          std::memcpy(key.data() + 3, ne.base + i * ne.stride, 12);
          group[i] = group_of.emplace(key, static_cast<int>(group_of.size())).first->second;
        }
        std::vector<Vec3> sum(group_of.size(), Vec3{0, 0, 0});
        for (const Tri& t : faces) {
          const Vec3 n = cross(points[t[1]] - points[t[0]], points[t[2]] - points[t[0]]);  // twice the area, oriented
          for (int v : t) sum[group[v]] = sum[group[v]] + n;
        }
        for (size_t i = 0; i < ne.count; ++i) {
          const Vec3 sv = sum[group[i]];
          const double len = norm(sv);
          if (!(len > 0)) continue;  // a vertex of no face keeps its normal
          const double n[3] = {sv.x / len, sv.y / len, sv.z / len};
          for (int k = 0; k < 3; ++k) write_component(ne.base + i * ne.stride + 4 * k, TINYGLTF_COMPONENT_TYPE_FLOAT, false, n[k]);
        }
      }
    }
    if (options.draco_bits > 0) encode_draco(file, prim, count, options.draco_bits);
  }
  if (notes && !rounded_type.empty())
    notes->push_back("POSITION is stored as " + rounded_type + ": the marked positions were rounded to it (up to " +
                     std::to_string(rounding) + ")");
  if (notes && options.recompute_normals)
    notes->push_back(normals_missing ? "--recompute-normals: a primitive has no NORMAL; nothing recomputed there"
                                     : "NORMAL recomputed from the marked positions (TANGENT kept)");
  return patched_files(source, file.model, out, options.draco_bits > 0, notes);
}

void gltf_primitive_data(const GltfFile& source, std::vector<Vec3>& points, std::vector<Tri>& faces,
                         std::vector<VertexAttribute>& attributes) {
  GltfFile& file = const_cast<GltfFile&>(source);  // elements_of only reads here
  points.clear();
  faces.clear();
  attributes.clear();
  // The attributes every part has (with the same number of components), the parts' values one after the other.
  const tinygltf::Primitive& first = file.model.meshes[file.mesh].primitives[file.primitive];
  for (const auto& [name, accessor] : first.attributes) {
    if (name == "POSITION") continue;
    VertexAttribute a;
    a.name = name;
    bool everywhere = true;
    for (const auto& [m, p] : file.parts) {
      const tinygltf::Primitive& prim = file.model.meshes[m].primitives[p];
      const auto it = prim.attributes.find(name);
      if (it == prim.attributes.end()) {
        everywhere = false;
        break;
      }
      const Elements e = elements_of(file.model, it->second, file, name);
      if (a.components != 0 && a.components != e.components) {
        everywhere = false;
        break;
      }
      a.components = e.components;
      a.integer = e.type != TINYGLTF_COMPONENT_TYPE_FLOAT && e.type != TINYGLTF_COMPONENT_TYPE_DOUBLE && !e.normalized;
      const int csize = component_size(e.type);
      for (size_t i = 0; i < e.count; ++i)
        for (int k = 0; k < e.components; ++k)
          a.values.push_back(read_component(e.base + i * e.stride + k * csize, e.type, e.normalized));
    }
    if (everywhere) attributes.push_back(std::move(a));
  }
  for (size_t part = 0; part < file.parts.size(); ++part) {
    const tinygltf::Primitive& prim = file.model.meshes[file.parts[part].first].primitives[file.parts[part].second];
    const std::vector<Vec3> pts = positions_of(file, prim);
    const int offset = static_cast<int>(points.size());
    for (Tri t : triangles_of(file, prim, static_cast<long long>(pts.size()))) {
      for (int& v : t) v += offset;
      faces.push_back(t);
    }
    points.insert(points.end(), pts.begin(), pts.end());
  }
}

std::vector<std::pair<std::string, std::string>> format_gltf_replaced(const GltfFile& source, const TransferredMesh& mesh,
                                                                      const std::string& out, std::vector<std::string>* notes) {
  GltfFile file = source;
  tinygltf::Model& model = file.model;
  tinygltf::Primitive& prim = model.meshes[file.mesh].primitives[file.primitive];
  bool draco = false, targets = false;
  for (const auto& [m, p] : file.parts) {
    tinygltf::Primitive& part = model.meshes[m].primitives[p];
    draco = draco || has_draco(part);
    targets = targets || !part.targets.empty();
    part.extensions.erase(kDraco);
    part.targets.clear();
  }
  file.decoded.clear();
  drop_extension_if_unused(model, kDraco);
  if (notes && draco) notes->push_back("the Draco primitive is written uncompressed");
  if (notes && targets) notes->push_back("the primitive's morph targets cannot follow a remesh: dropped");
  // Several parts (a model split by material) become one primitive, the first part's, with its material.
  const std::vector<std::pair<int, int>> removed(file.parts.begin() + 1, file.parts.end());
  if (notes && !removed.empty())
    notes->push_back("the mesh's " + std::to_string(file.parts.size()) + " primitives become one, with the first's material (" +
                     std::to_string(removed.size()) + " removed)");
  const int b = binary_buffer(model);
  const size_t n = mesh.points.size();
  // The primitive's old accessors that nothing else names lose their data (compaction drops its bytes).
  std::vector<int> old_accessors;
  for (const auto& [m, p] : file.parts) {
    const tinygltf::Primitive& part = model.meshes[m].primitives[p];
    for (const auto& [name, a] : part.attributes) old_accessors.push_back(a);
    if (part.indices >= 0) old_accessors.push_back(part.indices);
  }
  std::vector<char> named_elsewhere(model.accessors.size(), 0);
  const auto mark = [&](int a) {
    if (a >= 0 && a < static_cast<int>(named_elsewhere.size())) named_elsewhere[a] = 1;
  };
  for (int m = 0; m < static_cast<int>(model.meshes.size()); ++m)
    for (int p = 0; p < static_cast<int>(model.meshes[m].primitives.size()); ++p) {
      if (std::find(file.parts.begin(), file.parts.end(), std::make_pair(m, p)) != file.parts.end()) continue;
      const tinygltf::Primitive& o = model.meshes[m].primitives[p];
      for (const auto& [name, a] : o.attributes) mark(a);
      mark(o.indices);
      for (const auto& t : o.targets)
        for (const auto& [name, a] : t) mark(a);
    }
  for (const tinygltf::Animation& an : model.animations)
    for (const tinygltf::AnimationSampler& sm : an.samplers) {
      mark(sm.input);
      mark(sm.output);
    }
  for (const tinygltf::Skin& sk : model.skins)
    mark(sk.inverseBindMatrices);
  std::map<std::string, int> replaced;
  for (const auto& [name, old_index] : prim.attributes) {
    const tinygltf::Accessor old = model.accessors[old_index];
    tinygltf::Accessor a;
    a.componentType = old.componentType == TINYGLTF_COMPONENT_TYPE_DOUBLE ? TINYGLTF_COMPONENT_TYPE_FLOAT : old.componentType;
    a.normalized = old.normalized;
    a.type = old.type;
    a.count = n;
    const int comps = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(old.type));
    const int csize = component_size(a.componentType);
    std::vector<unsigned char> bytes(n * comps * csize);
    const VertexAttribute* from = nullptr;
    for (const VertexAttribute& t : mesh.attributes)
      if (t.name == name) from = &t;
    if (name != "POSITION" && (!from || from->components != comps)) {
      if (notes) notes->push_back("attribute " + name + " could not be carried onto the remesh: dropped");
      continue;
    }
    std::vector<double> lo(comps, std::numeric_limits<double>::infinity()), hi(comps, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < comps; ++k) {
        const double v = name == "POSITION" ? (k == 0 ? mesh.points[i].x : k == 1 ? mesh.points[i].y : mesh.points[i].z)
                                            : from->values[i * comps + k];
        const double stored = write_component(bytes.data() + (i * comps + k) * csize, a.componentType, a.normalized, v);
        lo[k] = std::min(lo[k], stored);
        hi[k] = std::max(hi[k], stored);
      }
    if (name == "POSITION" || !old.minValues.empty()) a.minValues = lo, a.maxValues = hi;
    a.bufferView = append_view(model, b, bytes, TINYGLTF_TARGET_ARRAY_BUFFER);
    model.accessors.push_back(a);
    replaced[name] = static_cast<int>(model.accessors.size()) - 1;
  }
  prim.attributes = replaced;
  std::vector<unsigned char> idx(mesh.faces.size() * 12);
  for (size_t f = 0; f < mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t x = static_cast<std::uint32_t>(mesh.faces[f][k]);
      std::memcpy(idx.data() + (f * 3 + k) * 4, &x, 4);
    }
  tinygltf::Accessor i;
  i.bufferView = append_view(model, b, idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  i.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  i.type = TINYGLTF_TYPE_SCALAR;
  i.count = mesh.faces.size() * 3;
  model.accessors.push_back(i);
  prim.indices = static_cast<int>(model.accessors.size()) - 1;
  for (int a : old_accessors)
    if (a >= 0 && a < static_cast<int>(named_elsewhere.size()) && !named_elsewhere[a]) {
      model.accessors[a].bufferView = -1;
      model.accessors[a].byteOffset = 0;
    }
  return patched_files(source, model, out, true, notes, removed);
}

namespace {

// One part's base colours (gltf_base_colors), `count` vertices.
bool part_base_colors(GltfFile& file, const tinygltf::Primitive& prim, long long count, std::vector<std::array<double, 3>>& colors,
                      std::string& why) {
  const tinygltf::Model& model = file.model;
  colors.assign(static_cast<size_t>(count), {1.0, 1.0, 1.0});
  std::array<double, 4> factor{1, 1, 1, 1};
  int texture = -1, texcoord = 0;
  if (prim.material >= 0 && prim.material < static_cast<int>(model.materials.size())) {
    const tinygltf::PbrMetallicRoughness& pbr = model.materials[prim.material].pbrMetallicRoughness;
    for (size_t k = 0; k < 4 && k < pbr.baseColorFactor.size(); ++k) factor[k] = pbr.baseColorFactor[k];
    texture = pbr.baseColorTexture.index;
    texcoord = pbr.baseColorTexture.texCoord;
  }
  const auto color0 = prim.attributes.find("COLOR_0");
  if (texture < 0 || texture >= static_cast<int>(model.textures.size())) {
    if (color0 != prim.attributes.end()) {
      const Elements e = elements_of(file.model, color0->second, file, "COLOR_0");
      const int csize = component_size(e.type);
      for (size_t i = 0; i < e.count && i < colors.size(); ++i)
        for (int k = 0; k < 3; ++k) colors[i][k] = factor[k] * read_component(e.base + i * e.stride + k * csize, e.type, e.normalized);
      return true;
    }
    if (prim.material < 0) {
      why = "the primitive has no material and no COLOR_0";
      return false;
    }
    for (auto& c : colors) c = {factor[0], factor[1], factor[2]};
    return true;
  }
  const int source_image = model.textures[texture].source;
  if (source_image < 0 || source_image >= static_cast<int>(model.images.size())) {
    why = "the base-colour texture names no image (an extension's image format, such as KTX2, which hwm cannot decode)";
    return false;
  }
  const tinygltf::Image& im = model.images[source_image];
  std::string bytes;
  if (im.bufferView >= 0 && im.bufferView < static_cast<int>(model.bufferViews.size())) {
    const tinygltf::BufferView& v = model.bufferViews[im.bufferView];
    const std::vector<unsigned char>& b = model.buffers.at(v.buffer).data;
    if (v.byteOffset + v.byteLength > b.size()) {
      why = "the base-colour image reaches beyond its buffer";
      return false;
    }
    bytes.assign(b.begin() + v.byteOffset, b.begin() + v.byteOffset + v.byteLength);
  } else if (im.uri.rfind("data:", 0) == 0) {
    bytes = tinygltf::base64_decode(im.uri.substr(im.uri.find(',') + 1));
  } else {
    try {
      bytes = read_file((std::filesystem::path(file.folder) / im.uri).string());
    } catch (const Error& e) {
      why = std::string("the base-colour image cannot be read: ") + e.what();
      return false;
    }
  }
  int w = 0, h = 0, n = 0;
  unsigned char* pixels = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                                static_cast<int>(bytes.size()), &w, &h, &n, 3);
  if (!pixels) {
    why = "the base-colour image (" + (im.mimeType.empty() ? im.uri : im.mimeType) + ") does not decode: " + stbi_failure_reason();
    return false;
  }
  const auto uv = prim.attributes.find("TEXCOORD_" + std::to_string(texcoord));
  if (uv == prim.attributes.end()) {
    stbi_image_free(pixels);
    why = "the material's texture reads TEXCOORD_" + std::to_string(texcoord) + ", which the primitive lacks";
    return false;
  }
  const Elements e = elements_of(file.model, uv->second, file, "TEXCOORD");
  const int csize = component_size(e.type);
  for (size_t i = 0; i < e.count && i < colors.size(); ++i) {
    const double u = read_component(e.base + i * e.stride, e.type, e.normalized);
    const double v = read_component(e.base + i * e.stride + csize, e.type, e.normalized);
    const auto wrap = [](double t, int size) {
      const double f = t - std::floor(t);
      return std::clamp(static_cast<int>(f * size), 0, size - 1);
    };
    const unsigned char* p = pixels + (static_cast<size_t>(wrap(v, h)) * w + wrap(u, w)) * 3;
    for (int k = 0; k < 3; ++k) colors[i][k] = factor[k] * p[k] / 255.0;
  }
  stbi_image_free(pixels);
  return true;
}

}  // namespace

bool gltf_base_colors(const GltfFile& source, std::vector<std::array<double, 3>>& colors, std::string& why) {
  GltfFile& file = const_cast<GltfFile&>(source);  // elements_of only reads here
  colors.clear();
  bool any = false;
  for (size_t part = 0; part < file.parts.size(); ++part) {
    const tinygltf::Primitive& prim = file.model.meshes[file.parts[part].first].primitives[file.parts[part].second];
    std::vector<std::array<double, 3>> c;
    std::string part_why;
    const long long count = file.offsets[part + 1] - file.offsets[part];
    if (part_base_colors(file, prim, count, c, part_why)) any = true;
    else c.assign(static_cast<size_t>(count), {0.8, 0.8, 0.82}), why = part_why;
    colors.insert(colors.end(), c.begin(), c.end());
  }
  return any;
}

std::string format_plain_gltf(std::span<const Vec3> points, std::span<const Tri> faces, bool glb) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "hwm";
  model.buffers.emplace_back();
  std::vector<unsigned char> pos(points.size() * 12), idx(faces.size() * 12);
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < points.size(); ++i) {
    const double v[3] = {points[i].x, points[i].y, points[i].z};
    for (int k = 0; k < 3; ++k) {
      const double s = write_component(pos.data() + i * 12 + k * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, false, v[k]);
      lo[k] = std::min(lo[k], s);
      hi[k] = std::max(hi[k], s);
    }
  }
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t x = static_cast<std::uint32_t>(faces[f][k]);
      std::memcpy(idx.data() + f * 12 + k * 4, &x, 4);
    }
  tinygltf::Accessor a;
  a.bufferView = append_view(model, 0, pos, TINYGLTF_TARGET_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = TINYGLTF_TYPE_VEC3;
  a.count = points.size();
  if (!points.empty()) a.minValues = lo, a.maxValues = hi;
  model.accessors.push_back(a);
  tinygltf::Accessor i;
  i.bufferView = append_view(model, 0, idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  i.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  i.type = TINYGLTF_TYPE_SCALAR;
  i.count = faces.size() * 3;
  model.accessors.push_back(i);
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = 0;
  prim.indices = 1;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  // A .gltf gets its buffer embedded (one file, as hwm's other writers write).
  if (!glb) model.buffers[0].uri = "data:application/octet-stream;base64,";
  return serialized(model, glb);
}

}  // namespace hwm
