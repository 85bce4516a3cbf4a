// A glTF file's look (gltf_internal.h): its marked primitives' attributes for carrying onto a remesh, the
// primitive replaced by the remesh, and the base colour per vertex for the texture map.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>

#include <stb_image.h>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/gltf_internal.h"

namespace hwm {

using namespace gltf_detail;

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

namespace {

// The remeshed parts' old accessors that nothing else in the file names (another primitive, a morph target, an
// animation, a skin): they lose their data, and compaction drops its bytes.
std::vector<int> orphaned_accessors(const GltfFile& file) {
  const tinygltf::Model& model = file.model;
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
  for (const tinygltf::Skin& sk : model.skins) mark(sk.inverseBindMatrices);
  std::vector<int> orphans;
  for (int a : old_accessors)
    if (a >= 0 && a < static_cast<int>(named_elsewhere.size()) && !named_elsewhere[a]) orphans.push_back(a);
  return orphans;
}

// One new accessor per attribute of the primitive, with the remesh's values (POSITION its points), in buffer
// `b`; the attributes the transfer could not carry are dropped with a note. Returns name -> accessor.
std::map<std::string, int> replaced_attributes(tinygltf::Model& model, const tinygltf::Primitive& prim, int b,
                                               const TransferredMesh& mesh, std::vector<std::string>* notes) {
  const size_t n = mesh.points.size();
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
  return replaced;
}

}  // namespace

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
  const std::vector<int> orphans = orphaned_accessors(file);
  prim.attributes = replaced_attributes(model, prim, b, mesh, notes);
  prim.indices = append_index_accessor(model, b, mesh.faces);
  for (int a : orphans) {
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

}  // namespace hwm
