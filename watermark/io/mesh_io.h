// Mesh files: OBJ, OFF and PLY (ASCII and binary) read by strict parsers of our own, STL through OpenMesh,
// .gz compressed variants of any of them. OpenMesh 9's importers pass coordinates through float and
// silently drop non-manifold faces, which breaks the bit-exact round trip and the "clear error" rule, hence
// the own parsers for the formats that carry exact coordinates. Writing is atomic and keeps every coordinate
// exactly (shortest round-trip decimal) unless a number of significant digits is given.
#pragma once

#include <string>

#include "core/mesh.h"

namespace hwm {

struct ReadOptions {
  bool triangulate = false;  // fan-triangulate polygons instead of refusing them
  bool validate = true;      // run validate_mesh (manifold, finite, no isolated vertex)
};

// Throws MeshError naming the file and the problem.
Mesh read_mesh(const std::string& path, const ReadOptions& options = {});

struct WriteOptions {
  int precision = 0;     // significant digits per coordinate; 0 = exact (shortest round-trip form)
  bool binary = false;   // PLY only: binary little-endian with double coordinates
};

// Writes by extension (.obj, .off, .ply) atomically; throws Error on an unknown extension or I/O failure.
void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options = {});
std::string format_mesh(const Mesh& mesh, const std::string& extension, const WriteOptions& options = {});

// Rounds x to `digits` significant decimal digits exactly as the writers print it, so that a value passed
// through round_to_digits is written and read back unchanged. digits <= 0 returns x.
double round_to_digits(double x, int digits);
Vec3 round_to_digits(const Vec3& v, int digits);

}  // namespace hwm
