// What the glTF sources of watermark/io share: the model as read (GltfFile) and the accessor helpers.
// gltf_accessors.cpp holds the helpers, gltf_io.cpp reads (tinygltf, Draco decoding, the choice of the
// primitives), gltf_write.cpp writes back (positions, Draco encoding, a new file), gltf_patch.cpp patches the
// file's own JSON, gltf_look.cpp carries a file's look (attributes onto a remesh, the base colour per vertex).
// tinygltf's header stays inside these five files.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "io/gltf_io.h"

namespace tinygltf {
// In libtinygltf, declared by its implementation part.
std::string base64_encode(unsigned char const*, unsigned int len);
std::string base64_decode(std::string const& s);
}  // namespace tinygltf

namespace hwm {

// The model as tinygltf read it, the primitives read, and, for a Draco primitive, its decoded attributes.
struct GltfFile {
  tinygltf::Model model;
  std::string path, folder;
  bool binary = false;
  int mesh = -1, primitive = -1;  // the first part
  // The primitives read, in order: one, or every triangle primitive of one mesh or of every untransformed
  // mesh (a model its exporter split by material); the file's vertices are theirs one after the other, part
  // k's from offsets[k].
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

namespace gltf_detail {

inline constexpr const char* kDraco = "KHR_draco_mesh_compression";
using ojson = nlohmann::ordered_json;
// Files to write: (path, bytes), the main file last.
using Files = std::vector<std::pair<std::string, std::string>>;

// Where an accessor's elements lie: the bytes of element i start at base + i * stride.
struct Elements {
  unsigned char* base = nullptr;
  size_t stride = 0, count = 0;
  int components = 0, type = 0;
  bool normalized = false;
};

[[noreturn]] void gltf_fail(const std::string& path, const std::string& why);

int component_size(int type);

std::string component_name(int type);

// The range a normalized integer component maps onto [-1, 1] or [0, 1] with (glTF 2.0, 3.11).
double normalized_scale(int type);

double read_component(const unsigned char* p, int type, bool normalized);

// Stores v in the component's type (integers rounded to nearest and clamped); returns the value stored.
double write_component(unsigned char* p, int type, bool normalized, double v);

Elements elements_of(tinygltf::Model& model, int accessor_index, const GltfFile& file, const std::string& what);

bool has_draco(const tinygltf::Primitive& p);

int mode_of(const tinygltf::Primitive& p);

// The triangles of a primitive (its index list, or 0..n-1 without one), checked against the vertex count.
std::vector<Tri> triangles_of(GltfFile& file, const tinygltf::Primitive& prim, long long vertices);

std::vector<Vec3> positions_of(GltfFile& file, const tinygltf::Primitive& prim);

// Appends `bytes` to buffer `b` at a 4-byte boundary; returns the new bufferView's index.
int append_view(tinygltf::Model& model, int b, const std::vector<unsigned char>& bytes, int target);

// A uint32 index accessor of `faces` in a new bufferView of buffer `b`; returns its index.
int append_index_accessor(tinygltf::Model& model, int b, std::span<const Tri> faces);

int binary_buffer(tinygltf::Model& model);

void drop_extension_if_unused(tinygltf::Model& model, const std::string& name);

void add_extension(tinygltf::Model& model, const std::string& name);

bool glb_path(const std::string& out);

// The files of `model` (the file's model after the writing changed it) for `out`, `out` last: the file's
// own JSON with only what the writing changed replaced (the chosen primitive's accessors, its Draco
// extension, new bufferViews, the buffers' lengths and places), so that every other property keeps its
// value, its key order and any property tinygltf does not know. A .glb holds buffer 0 in its BIN chunk;
// every other buffer, and all of a .gltf's, goes to a .bin file beside the output named after it (a data:
// URI buffer stays embedded); external images are copied beside the output when it goes to another folder.
Files patched_files(const GltfFile& src, const tinygltf::Model& model_in, const std::string& out, bool compress,
                    std::vector<std::string>* notes, const std::vector<std::pair<int, int>>& removed = {});

}  // namespace gltf_detail
}  // namespace hwm
