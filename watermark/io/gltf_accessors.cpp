// The accessor helpers of the glTF sources (io/gltf_internal.h): component types and their sizes, reading and
// writing a normalised component, an accessor's elements, a primitive's triangles and positions, and appending
// buffer views, index accessors and extensions to a model.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "core/error.h"
#include "io/file_names.h"
#include "io/gltf_internal.h"

namespace hwm {

namespace gltf_detail {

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

int append_index_accessor(tinygltf::Model& model, int b, std::span<const Tri> faces) {
  std::vector<unsigned char> bytes(faces.size() * 12);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t x = static_cast<std::uint32_t>(faces[f][k]);
      std::memcpy(bytes.data() + (f * 3 + k) * 4, &x, 4);
    }
  tinygltf::Accessor a;
  a.bufferView = append_view(model, b, bytes, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  a.type = TINYGLTF_TYPE_SCALAR;
  a.count = faces.size() * 3;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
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

bool glb_path(const std::string& out) { return lower_extension(out) == ".glb"; }

}  // namespace gltf_detail

}  // namespace hwm
