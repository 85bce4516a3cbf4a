// glTF 2.0 files (.gltf with its buffers and images, .glb) through Debian's tinygltf, primitives stored with
// KHR_draco_mesh_compression through libdraco; positions as float32 or quantized (KHR_mesh_quantization:
// normalized or plain integers), read as the accessor's values in the mesh's own frame. Reading yields the
// surface of the primitives read: ReadOptions::primitive, or the largest candidate that
// ReadOptions::primitive_filter accepts, a candidate being one triangle primitive, one mesh's triangle
// primitives together, or every untransformed mesh's (a model its exporter split by material). With
// ReadOptions::capture the whole model is kept; writing it back (format_gltf) changes the POSITION values
// and min/max of the primitives read and nothing else: every other accessor, the indices, materials,
// textures, images (their bytes are never decoded or re-encoded), nodes, animations, extensions and extras
// are written as they were read, in the file's own JSON. A Draco primitive read is written uncompressed
// unless draco_bits asks for Draco again. tinygltf's headers stay inside the gltf_*.cpp files
// (gltf_internal.h).
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/mesh_io.h"
#include "remesh/transfer.h"

namespace hwm {

// The model of a glTF file as read (defined in gltf_io.cpp).
struct GltfFile;

// Reads the primitive of a glTF file (the file's vertices, not yet welded: parse_mesh welds). `data` is the
// file's bytes, `path` its name (its folder holds a .gltf's external buffers and images).
Mesh read_gltf(std::string_view data, const std::string& path, const ReadOptions& options);

struct GltfWriteOptions {
  int draco_bits = 0;  // > 0: the marked primitive is written with KHR_draco_mesh_compression, positions on this many bits
  // Recompute the marked primitive's NORMAL from the marked positions (area-weighted over the faces of each
  // vertex's copies that share its position and its old normal, so hard edges stay hard); TANGENT is kept.
  bool recompute_normals = false;
};

// The files that writing `file` with the chosen primitive's POSITION set to `points` (one per vertex of the
// file, in the file's order) to `out` makes: (path, bytes), `out` last (.glb; or .gltf with its buffers in
// .bin files beside it and the external images copied there). `notes` receives what the writing changed
// besides the positions (the rounding of quantized positions, a Draco primitive written uncompressed).
std::vector<std::pair<std::string, std::string>> format_gltf(const GltfFile& file, std::span<const Vec3> points,
                                                             const std::string& out, const GltfWriteOptions& options = {},
                                                             std::vector<std::string>* notes = nullptr);

// The marked primitive as its file stores it, for carrying its attributes onto a remesh (remesh/transfer.h):
// its vertices, its triangles over them, and every attribute but POSITION per vertex (as doubles: normalized
// integers as their [0, 1] or [-1, 1] values).
void gltf_primitive_data(const GltfFile& file, std::vector<Vec3>& points, std::vector<Tri>& faces,
                         std::vector<VertexAttribute>& attributes);

// The files of `file` with its marked primitive replaced by `mesh` (a remesh carrying the primitive's
// attributes: every attribute of the primitive and its indices get new accessors, the old ones' bytes are
// dropped where no other part names them); everything else as format_gltf keeps it.
std::vector<std::pair<std::string, std::string>> format_gltf_replaced(const GltfFile& file, const TransferredMesh& mesh,
                                                                      const std::string& out,
                                                                      std::vector<std::string>* notes = nullptr);

// The marked primitive's base colour per vertex of the file (RGB in [0, 1]): its material's base-colour
// texture (decoded by stb_image, sampled at the nearest texel of the vertex's TEXCOORD, wrapping) times the
// base-colour factor, else its COLOR_0, else the factor. False, with `why`, when the primitive has no
// material colour at all or its texture cannot be decoded (KTX2, a missing file).
bool gltf_base_colors(const GltfFile& file, std::vector<std::array<double, 3>>& colors, std::string& why);

// The bytes of a new glTF file holding `points` (as float32) and `faces` alone (one mesh, one primitive, one
// node), for the outputs that have no file to keep (write_mesh to .glb or .gltf, the buffer embedded).
std::string format_plain_gltf(std::span<const Vec3> points, std::span<const Tri> faces, bool glb);

}  // namespace hwm
