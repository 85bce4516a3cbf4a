// A mesh file kept whole for a command that moves only its points (hwm embed, the viewer's save): the
// surface is read as read_mesh reads it (welded: mesh_io.h), and the file's bytes are kept, so that writing
// it back changes the coordinates of every copy of each vertex and nothing else. OBJ: every line but the
// three numbers of each `v` line is written byte for byte (vt, vn, v/vt/vn face indices, groups, mtllib,
// usemtl, smoothing groups, comments, a vertex colour after the coordinates); PLY: every other property and
// element, and the face list, byte for byte (ASCII: the tokens around x, y and z; binary: x, y and z
// overwritten in place in their own type, float32 rounded); glTF: gltf_io.h. OFF and STL hold nothing beyond
// positions, faces and colours, which write_mesh keeps: they are written by write_mesh from the surface. A
// .gz input is written uncompressed, a UTF-16 one as UTF-8.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "io/mesh_io.h"

namespace hwm {

class AtomicFileWriter;

struct MeshAsset {
  std::string path;
  std::string extension;  // lowercase, without .gz: ".obj", ".ply", ".gltf", ...
  FileCapture capture;
  std::vector<int> surface_of;  // file vertex -> surface vertex
  long long welded_copies = 0;  // file vertices that are copies of an earlier one

  // Whether writing to `out` keeps the file (an output of the input's own format; .gltf and .glb are one).
  // `binary`: the output is asked for in binary (--binary), which an ASCII PLY's splice cannot give.
  bool keeps(const std::string& out, bool binary = false) const;
  // What writing the surface to `out` with write_mesh would not carry of this file ("vt lines", "attribute
  // TEXCOORD_0", "12,345 copies of seam vertices", ...): empty when it would carry everything.
  std::vector<std::string> lost_by_plain_write(const std::string& out) const;
  // The same in one line for a command's notes ("not carried by OUT (written from the surface): ..."), or "".
  std::string lost_note(const std::string& out) const;
};

// Reads `path` as read_mesh does (with `options`' checks and report) and keeps the file in `asset`.
Mesh read_asset(const std::string& path, const ReadOptions& options, MeshAsset& asset);

struct AssetWriteOptions {
  int precision = 0;   // significant digits of a text format's coordinates; 0 = exact
  int draco_bits = 0;  // glTF: compress the marked primitive with Draco, positions on this many bits
  bool recompute_normals = false;  // glTF: recompute NORMAL from the marked positions (gltf_io.h)
};

// Writes `asset` to `out` with `surface_points` (one per surface vertex) at every copy of each vertex, in
// two steps as MeshFileWriter does: the constructor formats every file into temporaries (throwing Error on
// a problem), commit() puts them in place. `out` must be one that asset.keeps(). `notes` receives what the
// writing changed besides the positions (float32 rounding, a Draco primitive written uncompressed, ...).
class AssetFileWriter {
 public:
  AssetFileWriter(const MeshAsset& asset, std::span<const Vec3> surface_points, const std::string& out,
                  const AssetWriteOptions& options = {}, std::vector<std::string>* notes = nullptr);
  ~AssetFileWriter();
  AssetFileWriter(const AssetFileWriter&) = delete;
  AssetFileWriter& operator=(const AssetFileWriter&) = delete;
  void commit();

 private:
  std::vector<std::unique_ptr<AtomicFileWriter>> files_;  // the output last
};

// Writes `surface_points` to `out`: through the asset when it keeps `out`, else with write_mesh (the
// surface's faces and colours), adding to `notes` what the file held that `out` does not carry.
void write_surface(const MeshAsset& asset, const MeshView& surface, const std::string& out, const WriteOptions& wo,
                   const AssetWriteOptions& ao = {}, std::vector<std::string>* notes = nullptr);

// Writes `version`, a copy of `original` (the asset's surface) with its points moved or its connectivity
// changed (an attack, a save from the viewer): through write_surface when the faces are the original's,
// else with write_mesh, saying in `notes` that `out` then holds the mesh alone. `asset` may be null.
void write_version(const MeshAsset* asset, const Mesh& original, const Mesh& version, const std::string& out,
                   const WriteOptions& wo, std::vector<std::string>* notes = nullptr);

// The file's look per surface vertex, for the viewer's and --batch's "texture" map: a glTF's base-colour
// texture sampled at each vertex (gltf_base_colors; a vertex's first copy in the file decides), or the file's
// vertex colours (PLY, OFF, OBJ). Empty, with `why`, when the file holds no colour.
std::vector<std::array<float, 3>> surface_colors(const MeshAsset& asset, const Mesh& surface, std::string& why);

// Writes a remesh of the asset's surface to `out`, carrying the file's look (remesh/transfer.h): a glTF
// output of a glTF input gets its marked primitive replaced (UVs, colours, normals and every other
// attribute transferred, vertices split where the input's seams run; materials, images and every other part
// kept); a mesh with vertex colours (PLY, OFF, OBJ) gets them transferred. What cannot be carried is said in
// `notes` (an OBJ's vt and vn, stored per face corner). `normalized`: the remesh was made of the surface
// normalised to the unit sphere (remesh --normalize), which the file's vertices then follow.
void write_remesh(const MeshAsset& asset, const Mesh& surface, const Mesh& remeshed, bool normalized, const std::string& out,
                  const WriteOptions& wo, std::vector<std::string>* notes = nullptr);

}  // namespace hwm
