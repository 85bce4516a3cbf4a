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

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/file_names.h"
#include "io/gltf_internal.h"

namespace hwm {


using namespace gltf_detail;

namespace {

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

// tinygltf decodes every image by default (and fails on formats stb cannot read): hwm keeps image bytes
// as they are, so the loader only says yes.
bool keep_image_bytes(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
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

// `m` welded as the reader welds its output (only the weld settings of `options`).
void weld_as_read(Mesh& m, const ReadOptions& options) {
  ReadOptions w;
  w.weld = options.weld;
  w.weld_tolerance = options.weld_tolerance;
  weld_mesh(m, w);
}

// A candidate's parts read and welded as the reader would, for the caller's filter.
Mesh welded_parts(GltfFile& file, const std::vector<GltfPrimitiveInfo>& all, const std::vector<int>& c,
                  const ReadOptions& options) {
  Mesh candidate;
  std::vector<std::pair<int, int>> parts;
  for (int i : c) parts.emplace_back(all[i].mesh, all[i].primitive);
  read_parts(file, parts, candidate);
  weld_as_read(candidate, options);
  return candidate;
}

// The candidates: every triangle primitive, and every mesh's triangle primitives together (an exporter splits
// a model by material), largest first; `largest` is the largest single primitive, read when no filter chooses.
struct Candidates {
  std::vector<int> largest;
  std::vector<std::vector<int>> parts;
};

Candidates triangle_candidates(const GltfFile& file, const std::vector<GltfPrimitiveInfo>& all) {
  Candidates c;
  std::map<int, std::vector<int>> of_mesh;
  for (int i = 0; i < static_cast<int>(all.size()); ++i)
    if (all[i].mode == TINYGLTF_MODE_TRIANGLES && all[i].triangles > 0) {
      c.parts.push_back({i});
      of_mesh[all[i].mesh].push_back(i);
    }
  if (c.parts.empty()) return c;
  const auto size = [&](const std::vector<int>& p) {
    long long n = 0;
    for (int i : p) n += all[i].vertices;
    return n;
  };
  std::stable_sort(c.parts.begin(), c.parts.end(), [&](const auto& a, const auto& b) { return size(a) > size(b); });
  c.largest = c.parts[0];
  for (const auto& [m, parts] : of_mesh)
    if (parts.size() > 1) c.parts.push_back(parts);
  // Every triangle primitive of the scene together, when the meshes holding them are all placed without a
  // transform (an exporter that writes one mesh per material, as assimp does): their coordinates are then
  // in one frame.
  const std::vector<char> placed = untransformed_meshes(file.model);
  std::vector<int> scene;
  for (const auto& [m, parts] : of_mesh)
    if (m < static_cast<int>(placed.size()) && placed[m]) scene.insert(scene.end(), parts.begin(), parts.end());
  if (of_mesh.size() > 1 && scene.size() > 1 && std::all_of(of_mesh.begin(), of_mesh.end(), [&](const auto& e) {
        return e.first < static_cast<int>(placed.size()) && placed[e.first];
      }))
    c.parts.push_back(scene);
  std::stable_sort(c.parts.begin(), c.parts.end(), [&](const auto& a, const auto& b) { return size(a) > size(b); });
  return c;
}

// The first candidate the caller's filter takes (a semiregular one), else the largest single primitive.
std::vector<int> choose_parts(GltfFile& file, const std::vector<GltfPrimitiveInfo>& all, const Candidates& c,
                              const ReadOptions& options) {
  if (options.primitive_filter && c.parts.size() > 1)
    for (const std::vector<int>& parts : c.parts) {
      try {
        if (options.primitive_filter(welded_parts(file, all, parts, options))) return parts;
      } catch (const Error&) {
      }
    }
  return c.largest;
}

// The distinct positions of every other triangle primitive, and whether it is semiregular, for hwm info.
void describe_other_primitives(GltfFile& file, std::vector<GltfPrimitiveInfo>& all, const std::vector<int>& chosen_parts,
                               const ReadOptions& options) {
  for (GltfPrimitiveInfo& info : all) {
    if (info.mode != TINYGLTF_MODE_TRIANGLES) continue;
    if (std::find(chosen_parts.begin(), chosen_parts.end(), static_cast<int>(&info - all.data())) != chosen_parts.end()) continue;
    try {
      Mesh other;
      read_primitive(file, info.mesh, info.primitive, other);
      weld_as_read(other, options);
      info.positions = other.num_vertices();
      if (options.primitive_filter) info.semiregular = options.primitive_filter(other) ? 1 : 0;
    } catch (const Error&) {
    }
  }
}

// What an output of the input's file keeps beside the positions (the asset's capture).
void capture_file(const std::shared_ptr<GltfFile>& file, size_t primitives, size_t read, FileCapture& capture) {
  capture.gltf = file;
  const tinygltf::Primitive& prim = file->model.meshes[file->mesh].primitives[file->primitive];
  for (const auto& [name, accessor] : prim.attributes)
    if (name != "POSITION") capture.extras.push_back("attribute " + name);
  if (!file->model.materials.empty()) capture.extras.push_back(std::to_string(file->model.materials.size()) + " materials");
  if (!file->model.images.empty()) capture.extras.push_back(std::to_string(file->model.images.size()) + " images");
  if (primitives > read) capture.extras.push_back(std::to_string(primitives - read) + " other primitives");
  if (!file->model.animations.empty()) capture.extras.push_back("animations");
  if (!file->model.skins.empty()) capture.extras.push_back("skins");
}

}  // namespace

Mesh read_gltf(std::string_view data, const std::string& path, const ReadOptions& options) {
  std::shared_ptr<GltfFile> file = load(data, path);
  file->max_vertices = options.max_vertices;
  std::vector<GltfPrimitiveInfo> all;
  for (int m = 0; m < static_cast<int>(file->model.meshes.size()); ++m)
    for (int p = 0; p < static_cast<int>(file->model.meshes[m].primitives.size()); ++p) all.push_back(describe(*file, m, p));
  if (all.empty()) gltf_fail(path, "the glTF file holds no mesh");
  int chosen = options.primitive;
  if (chosen >= static_cast<int>(all.size()))
    gltf_fail(path, "--primitive " + std::to_string(chosen) + ": the file has " + std::to_string(all.size()) +
                        " primitives (0 to " + std::to_string(all.size() - 1) + "; hwm info lists them)");
  std::vector<int> chosen_parts;  // indices into `all`
  if (chosen >= 0) {
    chosen_parts = {chosen};
  } else {
    const Candidates c = triangle_candidates(*file, all);
    if (c.parts.empty()) {
      // hwm info describes such a file (a point cloud, lines) as it does any other; the other commands refuse it.
      if (options.lenient && options.report) {
        options.report->format = file->binary ? "glTF binary (GLB)" : "glTF";
        options.report->primitives = all;
        return Mesh{};
      }
      gltf_fail(path, "the glTF file holds no triangle primitive (" + std::to_string(all.size()) +
                          " primitive(s) of points or lines; hwm info lists them)");
    }
    chosen_parts = choose_parts(*file, all, c, options);
    chosen = chosen_parts[0];
  }
  if (options.report) {
    options.report->format = file->binary ? "glTF binary (GLB)" : "glTF";
    describe_other_primitives(*file, all, chosen_parts, options);
  }
  Mesh mesh;
  std::vector<std::pair<int, int>> parts;
  for (int i : chosen_parts) parts.emplace_back(all[i].mesh, all[i].primitive);
  read_parts(*file, parts, mesh);
  if (options.report) {
    options.report->primitives = all;
    options.report->primitive_read = chosen;
    options.report->primitives_read = chosen_parts;
  }
  if (options.capture) capture_file(file, all.size(), chosen_parts.size(), *options.capture);
  return mesh;
}

}  // namespace hwm
