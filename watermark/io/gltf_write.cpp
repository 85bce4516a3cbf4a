// Writing glTF files back (gltf_internal.h): the positions (and normals) written into the file's model, Draco
// encoding, and new files for the outputs that have none to keep; gltf_patch.cpp patches the file's own JSON.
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

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/gltf_internal.h"

namespace hwm {

using namespace gltf_detail;

namespace {

// ... and the writer never re-encodes one: the image keeps its uri or bufferView.
bool never_write_image(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) {
  return false;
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

// A model built from nothing (format_plain_gltf) serialized by tinygltf, its buffer embedded or in the BIN chunk.
std::string serialized(const tinygltf::Model& model, bool glb) {
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(never_write_image, nullptr);
  std::ostringstream text;
  if (!writer.WriteGltfSceneToStream(&model, text, !glb, glb)) throw Error("tinygltf could not write the model");
  return text.str();
}


// A Draco part's decoded data goes into buffer 0, each attribute in a bufferView of its own; returns whether a
// part was Draco-compressed.
bool undo_draco(GltfFile& file, const GltfWriteOptions& options, std::vector<std::string>* notes) {
  if (file.decoded.empty()) return false;
  bool was_draco = false;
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
  return was_draco;
}

// A part's POSITION written (its min and max too); the largest rounding the accessor's type made kept in
// `rounding`, the type's name in `rounded_type` when it is not a float type.
void write_positions(GltfFile& file, int position, std::span<const Vec3> points, double& rounding, std::string& rounded_type) {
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
}

// A part's NORMAL recomputed from the marked points. Copies of a vertex with the same old position and normal
// are one shading vertex (a UV seam's copies); copies with another normal stay apart (a hard edge).
void recompute_normals(GltfFile& file, const GltfFile& source, size_t part, const tinygltf::Primitive& prim,
                       std::span<const Vec3> points, long long count, const std::string& out) {
  const Elements ne = elements_of(file.model, prim.attributes.at("NORMAL"), file, "NORMAL");
  if (ne.components != 3 || ne.type != TINYGLTF_COMPONENT_TYPE_FLOAT)
    throw Error(out + ": --recompute-normals: NORMAL is not a float32 VEC3 accessor");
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
    const Vec3 n = face_normal(points, t);  // twice the area, oriented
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

}  // namespace

std::vector<std::pair<std::string, std::string>> format_gltf(const GltfFile& source, std::span<const Vec3> all_points,
                                                             const std::string& out, const GltfWriteOptions& options,
                                                             std::vector<std::string>* notes) {
  GltfFile file = source;
  if (static_cast<long long>(all_points.size()) != file.vertices)
    throw Error(out + ": internal: " + std::to_string(all_points.size()) + " points for " + std::to_string(file.vertices) + " vertices");
  if (options.draco_bits > 30) throw ParameterError("--draco-bits must be between 1 and 30");
  undo_draco(file, options, notes);
  double rounding = 0;
  std::string rounded_type;
  bool normals_missing = false;
  for (size_t part = 0; part < file.parts.size(); ++part) {
    tinygltf::Primitive& prim = file.model.meshes[file.parts[part].first].primitives[file.parts[part].second];
    const long long offset = file.offsets[part], count = file.offsets[part + 1] - offset;
    const std::span<const Vec3> points = all_points.subspan(static_cast<size_t>(offset), static_cast<size_t>(count));
    write_positions(file, prim.attributes.at("POSITION"), points, rounding, rounded_type);
    if (options.recompute_normals) {
      if (prim.attributes.find("NORMAL") == prim.attributes.end()) normals_missing = true;
      else recompute_normals(file, source, part, prim, points, count, out);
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

std::string format_plain_gltf(std::span<const Vec3> points, std::span<const Tri> faces, bool glb) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "hwm";
  model.buffers.emplace_back();
  std::vector<unsigned char> pos(points.size() * 12);
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < points.size(); ++i) {
    const double v[3] = {points[i].x, points[i].y, points[i].z};
    for (int k = 0; k < 3; ++k) {
      const double s = write_component(pos.data() + i * 12 + k * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, false, v[k]);
      lo[k] = std::min(lo[k], s);
      hi[k] = std::max(hi[k], s);
    }
  }
  tinygltf::Accessor a;
  a.bufferView = append_view(model, 0, pos, TINYGLTF_TARGET_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = TINYGLTF_TYPE_VEC3;
  a.count = points.size();
  if (!points.empty()) a.minValues = lo, a.maxValues = hi;
  model.accessors.push_back(a);
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = 0;
  prim.indices = append_index_accessor(model, 0, faces);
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
