// Mesh files: OBJ, OFF, PLY (ASCII and binary) and STL (ASCII and binary) read by strict parsers of our
// own, .gz compressed variants of the first three, and glTF 2.0 (.gltf, .glb; gltf_io.h) through tinygltf,
// its Draco primitives through libdraco. Whatever the format, the reader yields the surface: vertices at
// exactly the same position (the copies that UV seams, hard edges and triangle soups make) are one vertex,
// numbered by their first copy, and a face that welding collapses is dropped (both counted in the report;
// ReadOptions::weld_map says which file vertex became which). A file without copies reads unchanged, and so
// does a valid mesh that welding would make non-manifold (parts that only touch, ReadReport::weld_refused). Library importers (OpenMesh 9's among them) pass
// coordinates through float, silently drop non-manifold faces and print to the terminal, which breaks the
// bit-exact round trip and the "clear error" rule; hence the own parsers. Reading is bounded: every count in
// a header is checked against the bytes that follow and against ReadOptions::max_vertices before anything
// is allocated, a .gz file may not inflate beyond a fixed ratio of its size, and running out of memory is
// reported with the file name. Plain files are parsed from a read-only mapping, and a large OFF file of
// triangles in pieces at once (with the sequential reader's result and errors). Writing is atomic, a
// megabyte at a time (formatted in blocks at once, in order), and keeps every coordinate exactly (shortest
// round-trip decimal) unless a number of significant digits is given.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/digits.h"
#include "core/mesh.h"

namespace hwm {

// The default of ReadOptions::max_vertices (and of the CLI's --max-vertices): 50 million vertices, about
// 1.2 GB of coordinates, far above any mesh hwm is used on and far below what a forged header asks for.
inline constexpr long long kDefaultMaxVertices = 50'000'000;

// One primitive of a glTF file, as `hwm info` lists it.
struct GltfPrimitiveInfo {
  int mesh = 0, primitive = 0;   // indices in the file's meshes and the mesh's primitives
  std::string mesh_name;
  int mode = 4;                   // glTF mode: 4 triangles (the only one hwm marks), 0 points, 1 lines, 5 strip, 6 fan
  long long vertices = 0;         // POSITION's count
  long long positions = 0;        // distinct positions (the surface's vertices); 0 when not read
  long long triangles = 0;
  std::vector<std::string> attributes;  // TEXCOORD_0, NORMAL, ...
  int material = -1;
  std::string material_name;
  bool draco = false;             // stored with KHR_draco_mesh_compression
  std::string position_type;      // "float32", or the integer type of a quantized POSITION (KHR_mesh_quantization)
  int semiregular = -1;           // 1 or 0 as ReadOptions::primitive_filter says of it (welded); -1 not tested
};

// What the file held besides the triangles it yields, for `hwm info` (filled when ReadOptions::report is set).
struct ReadReport {
  std::string format;                   // "OFF", "OBJ", "PLY ascii", "PLY binary little-endian", "STL binary", ...
  std::map<int, long long> face_sides;  // number of sides -> faces of that size in the file (before triangulation)
  long long short_faces = 0;            // faces with fewer than 3 vertices (skipped when lenient)
  long long ignored_elements = 0;       // OBJ polylines ('l') and point elements ('p'), which hwm ignores
  long long stl_facets = 0;             // STL: facets in the file (their corners are merged by exact position)
  long long collapsed_facets = 0;       // STL: facets with two corners at the same position, dropped
  bool utf16 = false;                   // the text was UTF-16 (with a byte-order mark) and was read as such
  long long file_vertices = 0;          // vertices as the file stores them (before welding)
  long long welded_copies = 0;          // file vertices merged into an earlier one at the same position
  long long weld_collapsed = 0;         // faces that welding left with a repeated vertex, dropped
  std::string weld_refused;             // non-empty: the copies were left apart, welding would make this problem
  // glTF: every primitive of every mesh, and the one read (gltf_io.h).
  std::vector<GltfPrimitiveInfo> primitives;
  int primitive_read = -1;  // index into primitives (the first of primitives_read)
  std::vector<int> primitives_read;  // every primitive read: one, or a mesh's triangle primitives together
};

// What a reader keeps of the file for writing it back with new points and nothing else changed
// (mesh_asset.h): filled when ReadOptions::capture is set.
struct FileCapture {
  std::string bytes;  // the file's content as parsed (inflated, UTF-8)
  struct TextSpan {   // OBJ and ASCII PLY: where a vertex's coordinates lie in `bytes`
    size_t offset, length;
    int vertex;
    int axis;  // 0, 1, 2; or -1: x, y and z together with the separators between them (OBJ)
  };
  std::vector<TextSpan> text_spans;
  struct BinaryField {  // binary PLY: where one coordinate lies, and its type
    size_t offset;
    int vertex, axis;
    char type;  // 'f' float32, 'd' float64, 'i' another (integer) type: refused on writing
    bool big_endian;
  };
  std::vector<BinaryField> binary_fields;
  std::vector<std::string> extras;  // what the file carries besides positions and triangles, for the messages
  std::shared_ptr<struct GltfFile> gltf;  // a glTF file's model (gltf_io.h)
  // OBJ: the vt and vn lines, and per triangle corner (the triangles as read, polygons fanned as the reader
  // fans them) its v, vt and vn indices (-1 where absent), for carrying them onto a remesh (write_remesh);
  // the mtllib lines and the first usemtl line, which the remesh's OBJ keeps.
  std::vector<std::array<double, 3>> obj_uvs, obj_normals;
  std::vector<std::array<int, 3>> obj_corners;
  std::vector<std::string> obj_material_lines;
};

struct ReadOptions {
  bool triangulate = false;  // fan-triangulate polygons instead of refusing them
  bool validate = true;      // run validate_mesh (manifold, finite, no isolated vertex)
  bool lenient = false;      // skip faces with fewer than 3 vertices (counted in the report) instead of failing
  long long max_vertices = kDefaultMaxVertices;  // a file announcing or holding more is refused before allocating
  ReadReport* report = nullptr;
  // When set, receives the opposite half-edge table that validation built (for analyze()).
  std::vector<int>* opposites = nullptr;
  bool weld = true;                      // merge vertices at exactly the same position (off: --no-weld)
  double weld_tolerance = 0;             // > 0: also merge vertices closer than this (--weld-tolerance)
  std::vector<int>* weld_map = nullptr;  // receives file vertex -> surface vertex
  FileCapture* capture = nullptr;        // receives what writing the file back needs (mesh_asset.h)
  int primitive = -1;                    // glTF: the primitive to read (index in ReadReport::primitives); -1: automatic
  // glTF, automatic choice: the largest triangle primitive for which this returns true (the CLI passes a
  // semiregularity test); without it, or when it accepts none, the largest triangle primitive.
  std::function<bool(const Mesh&)> primitive_filter;
};

// Throws MeshError naming the file and the problem.
Mesh read_mesh(const std::string& path, const ReadOptions& options = {});
// The same from bytes already in memory; `name` is the file name used for the format and in messages
// (a trailing .gz is ignored: `data` must be the uncompressed content). Used by the fuzz targets.
Mesh parse_mesh(std::string_view data, const std::string& name, const ReadOptions& options = {});

// The welding that parse_mesh applies (options.weld, weld_tolerance, weld_map, report), for a mesh built
// elsewhere.
void weld_mesh(Mesh& mesh, const ReadOptions& options);

struct WriteOptions {
  int precision = 0;     // significant digits per coordinate; 0 = exact (shortest round-trip form)
  bool binary = false;   // PLY only: binary little-endian with double coordinates
};

// The arrays of a mesh as the writers read them: a Mesh, or points and faces held elsewhere (a hierarchy's
// level 0).
struct MeshView {
  std::span<const Vec3> points;
  std::span<const Tri> faces;
  std::span<const std::array<std::uint8_t, 3>> colors;
  MeshView(const Mesh& m) : points(m.points), faces(m.faces), colors(m.colors) {}  // NOLINT: implicit on purpose
  MeshView(std::span<const Vec3> p, std::span<const Tri> f, std::span<const std::array<std::uint8_t, 3>> c = {})
      : points(p), faces(f), colors(c) {}
  int num_vertices() const { return static_cast<int>(points.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
};

// Writes by extension (.obj, .off, .ply) atomically; throws Error on an unknown extension or I/O failure.
void write_mesh(const MeshView& mesh, const std::string& path, const WriteOptions& options = {});
// write_mesh in two steps, for a caller with work to do while the file is synced (hwm embed): the
// constructor formats the text into the temporary file (throwing as write_mesh does), commit() syncs it and
// puts it in place. Destroyed without commit(), it leaves nothing. `ahead`, when given, is format_faces of the
// first ahead->count faces of `mesh` for this path and options: written as the start of the face section,
// whose other faces are formatted after it.
class AtomicFileWriter;
struct FormattedFaces;
class MeshFileWriter {
 public:
  MeshFileWriter(const MeshView& mesh, const std::string& path, const WriteOptions& options = {},
                 const FormattedFaces* ahead = nullptr);
  ~MeshFileWriter();
  MeshFileWriter(const MeshFileWriter&) = delete;
  MeshFileWriter& operator=(const MeshFileWriter&) = delete;
  void commit();

 private:
  std::unique_ptr<AtomicFileWriter> file_;
};
std::string format_mesh(const Mesh& mesh, const std::string& extension, const WriteOptions& options = {});
// The text that writing `faces` to `path` gives them (the format from the extension, as write_mesh picks it),
// formatted ahead by a caller whose faces are final long before its points: hwm embed formats the first
// million faces while the marks of the coarser levels leave a core idle. Throws Error on a path
// write_mesh refuses, with its message.
struct FormattedFaces {
  std::string text;
  size_t count = 0;  // the faces it holds: the first `count` of the face section
};
FormattedFaces format_faces(std::span<const Tri> faces, const std::string& path, const WriteOptions& options = {});

// round_to_digits (what --precision N makes of a coordinate) is in core/digits.h, included above.

}  // namespace hwm
