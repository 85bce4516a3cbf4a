// Mesh files: OBJ, OFF, PLY (ASCII and binary) and STL (ASCII and binary) read by strict parsers of our
// own, .gz compressed variants of the first three. Library importers (OpenMesh 9's among them) pass
// coordinates through float, silently drop non-manifold faces and print to the terminal, which breaks the
// bit-exact round trip and the "clear error" rule; hence the own parsers. Reading is bounded: every count in
// a header is checked against the bytes that follow and against ReadOptions::max_vertices before anything
// is allocated, a .gz file may not inflate beyond a fixed ratio of its size, and running out of memory is
// reported with the file name. Plain files are parsed from a read-only mapping, and a large OFF file of
// triangles in pieces at once (with the sequential reader's result and errors). Writing is atomic, a
// megabyte at a time (formatted in blocks at once, in order), and keeps every coordinate exactly (shortest
// round-trip decimal) unless a number of significant digits is given.
#pragma once

#include <map>
#include <memory>
#include <span>
#include <string>

#include "core/mesh.h"

namespace hwm {

// The default of ReadOptions::max_vertices (and of the CLI's --max-vertices): 50 million vertices, about
// 1.2 GB of coordinates, far above any mesh hwm is used on and far below what a forged header asks for.
inline constexpr long long kDefaultMaxVertices = 50'000'000;

// What the file held besides the triangles it yields, for `hwm info` (filled when ReadOptions::report is set).
struct ReadReport {
  std::string format;                   // "OFF", "OBJ", "PLY ascii", "PLY binary little-endian", "STL binary", ...
  std::map<int, long long> face_sides;  // number of sides -> faces of that size in the file (before triangulation)
  long long short_faces = 0;            // faces with fewer than 3 vertices (skipped when lenient)
  long long ignored_elements = 0;       // OBJ polylines ('l') and point elements ('p'), which hwm ignores
  long long stl_facets = 0;             // STL: facets in the file (their corners are merged by exact position)
  long long collapsed_facets = 0;       // STL: facets with two corners at the same position, dropped
  bool utf16 = false;                   // the text was UTF-16 (with a byte-order mark) and was read as such
};

struct ReadOptions {
  bool triangulate = false;  // fan-triangulate polygons instead of refusing them
  bool validate = true;      // run validate_mesh (manifold, finite, no isolated vertex)
  bool lenient = false;      // skip faces with fewer than 3 vertices (counted in the report) instead of failing
  long long max_vertices = kDefaultMaxVertices;  // a file announcing or holding more is refused before allocating
  ReadReport* report = nullptr;
  // When set, receives the opposite half-edge table that validation built (for analyze(); issue 24).
  std::vector<int>* opposites = nullptr;
};

// Throws MeshError naming the file and the problem.
Mesh read_mesh(const std::string& path, const ReadOptions& options = {});
// The same from bytes already in memory; `name` is the file name used for the format and in messages
// (a trailing .gz is ignored: `data` must be the uncompressed content). Used by the fuzz targets.
Mesh parse_mesh(std::string_view data, const std::string& name, const ReadOptions& options = {});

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
// write_mesh in two steps, for a caller with work to do while the file is synced (hwm embed; issue 24): the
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
// million faces while the marks of the coarser levels leave a core idle (issue 24). Throws Error on a path
// write_mesh refuses, with its message.
struct FormattedFaces {
  std::string text;
  size_t count = 0;  // the faces it holds: the first `count` of the face section
};
FormattedFaces format_faces(std::span<const Tri> faces, const std::string& path, const WriteOptions& options = {});

// Rounds x to `digits` significant decimal digits exactly as the writers print it, so that a value passed
// through round_to_digits is written and read back unchanged. digits <= 0 returns x.
double round_to_digits(double x, int digits);
Vec3 round_to_digits(const Vec3& v, int digits);

}  // namespace hwm
