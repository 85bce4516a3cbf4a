// The file's own glTF JSON patched with what the writing changed (gltf_internal.h, patched_files): accessors,
// primitives, extension lists, compaction of the bytes nothing names any more, the buffers' and images' files.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <tuple>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/gltf_internal.h"

namespace hwm {

using namespace gltf_detail;

namespace {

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

}  // namespace hwm
