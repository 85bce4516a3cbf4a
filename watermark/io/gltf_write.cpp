// Writing glTF files back (gltf_internal.h): the file's own JSON patched, Draco encoding, compaction of the
// bytes nothing names any more, and new files for the outputs that have none to keep.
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

// A model built from nothing (format_plain_gltf) serialized by tinygltf, its buffer embedded or in the BIN chunk.
std::string serialized(const tinygltf::Model& model, bool glb) {
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(never_write_image, nullptr);
  std::ostringstream text;
  if (!writer.WriteGltfSceneToStream(&model, text, !glb, glb)) throw Error("tinygltf could not write the model");
  return text.str();
}

}  // namespace

namespace {

// The accessors the writing changed or added, into the file's JSON.
void patch_accessors(ojson& j, const tinygltf::Model& model, const tinygltf::Model& was) {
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
}

// The written primitives (indices, attributes, targets, material, Draco extension); a remesh of several parts is
// one primitive: the others are removed from their mesh (from the last); the extension lists.
void patch_primitives(ojson& j, const GltfFile& src, const tinygltf::Model& model,
                      const std::vector<std::pair<int, int>>& removed) {
  const tinygltf::Model& was = src.model;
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
  std::vector<std::pair<int, int>> gone = removed;
  std::sort(gone.rbegin(), gone.rend());
  for (const auto& [m, p] : gone) j["meshes"][m]["primitives"].erase(static_cast<size_t>(p));
  for (const auto& [key, now, before] : {std::tuple{"extensionsUsed", &model.extensionsUsed, &was.extensionsUsed},
                                         std::tuple{"extensionsRequired", &model.extensionsRequired, &was.extensionsRequired}})
    if (*now != *before) {
      if (now->empty()) j.erase(key);
      else j[key] = *now;
    }
}

// The bytes no part of the file names any more dropped from the buffers, where the file allows it.
void compact_buffers(ojson& j, tinygltf::Model& model, std::vector<std::string>* notes) {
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

// Names for the output's files beside it. The input's own files (its .gltf, external buffers and images) are
// never written over: an output name that is one of them takes a suffix (b.gltf beside an a.gltf whose buffer
// is b.bin writes b_1.bin).
class OutputNames {
 public:
  OutputNames(const GltfFile& src, const std::filesystem::path& folder) : folder_(folder), inputs_{src.path} {
    for (const tinygltf::Buffer& b : src.model.buffers)
      if (!b.uri.empty() && b.uri.rfind("data:", 0) != 0) inputs_.push_back((std::filesystem::path(src.folder) / b.uri).string());
    for (const tinygltf::Image& im : src.model.images)
      if (!im.uri.empty() && im.uri.rfind("data:", 0) != 0) inputs_.push_back((std::filesystem::path(src.folder) / im.uri).string());
  }
  std::string free_name(const std::string& base, const std::string& ext) {
    std::string name = base + ext;
    for (int k = 1; is_input(folder_ / name) || std::find(taken_.begin(), taken_.end(), name) != taken_.end(); ++k)
      name = base + "_" + std::to_string(k) + ext;
    taken_.push_back(name);
    return name;
  }

 private:
  bool is_input(const std::filesystem::path& p) const {
    for (const std::string& in : inputs_)
      if (same_file(p.string(), in)) return true;
    return false;
  }
  std::filesystem::path folder_;
  std::vector<std::string> inputs_;
  std::vector<std::string> taken_;  // names given to this output's files so far
};

// The buffers: a .glb's buffer 0 goes to its BIN chunk (returned), a data: URI buffer stays embedded, every
// other buffer to a .bin file beside the output.
const std::vector<unsigned char>* place_buffers(ojson& j, const tinygltf::Model& model, const tinygltf::Model& was,
                                                bool glb, const std::filesystem::path& out_folder, const std::string& stem,
                                                OutputNames& names, Files& files) {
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
      const std::string uri = names.free_name(stem + (i == 0 ? "" : "_" + std::to_string(i)), ".bin");
      jb["uri"] = uri;
      files.emplace_back((out_folder / uri).string(), std::string(b.data.begin(), b.data.end()));
    }
  }
  return bin;
}

// External images keep their relative name beside the output: copied there when it goes to another folder;
// where that name holds another file, the copy takes a name of its own (said in a note).
void copy_images(ojson& j, const GltfFile& src, const tinygltf::Model& model, const std::filesystem::path& out_folder,
                 const std::string& stem, OutputNames& names, Files& files, std::vector<std::string>* notes) {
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
      const std::string uri = (rel.parent_path() / names.free_name(stem + "_" + rel.stem().string(), rel.extension().string())).string();
      j["images"][i]["uri"] = uri;
      if (notes) notes->push_back(to.string() + " holds another image: this output's copy of " + im.uri + " is " + uri);
      files.emplace_back((out_folder / uri).string(), bytes);
      continue;
    }
    files.emplace_back(to.string(), bytes);
  }
}

}  // namespace

namespace gltf_detail {

// The files of `model` (the file's model after the writing changed it) for `out`, `out` last: the file's
// own JSON with only what the writing changed replaced (the chosen primitive's accessors, its Draco
// extension, new bufferViews, the buffers' lengths and places), so that every other property keeps its
// value, its key order and any property tinygltf does not know.
Files patched_files(const GltfFile& src, const tinygltf::Model& model_in, const std::string& out, bool compress,
                    std::vector<std::string>* notes, const std::vector<std::pair<int, int>>& removed) {
  ojson j = ojson::parse(src.json_text);
  tinygltf::Model model = model_in;
  patch_accessors(j, model, src.model);
  patch_primitives(j, src, model, removed);
  if (compress) compact_buffers(j, model, notes);
  const bool glb = glb_path(out);
  const std::filesystem::path out_folder = std::filesystem::path(out).parent_path();
  const std::string stem = std::filesystem::path(out).stem().string();
  Files files;
  OutputNames names(src, out_folder);
  const std::vector<unsigned char>* bin = place_buffers(j, model, src.model, glb, out_folder, stem, names, files);
  copy_images(j, src, model, out_folder, stem, names, files, notes);
  files.emplace_back(out, glb ? glb_bytes(j.dump(), bin) : j.dump(2) + "\n");
  return files;
}

}  // namespace gltf_detail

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
