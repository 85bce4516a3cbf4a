// Whole-mesh statistics for `hwm info` and the viewer's info panel: counts, topology (boundary loops,
// components, genus), bounding box and the per-level summary of the lazy-wavelet hierarchy.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "wavelet/lazy_wavelet.h"

namespace hwm {

struct LevelStats {
  int level = 0, vertices = 0, faces = 0, edges = 0;
  double mean_edge_length = 0;
};

struct MeshStats {
  int vertices = 0, faces = 0, edges = 0, boundary_loops = 0, components = 0, genus = 0;
  BoundingBox bbox;
  bool semiregular = false;
  int levels = 0;              // J
  std::string reason;          // why the analysis stopped (or why the mesh is not semiregular)
  std::vector<LevelStats> per_level;  // level 0 .. J
  std::map<int, int> base_valence_histogram;
};

double mean_edge_length(const std::vector<Vec3>& points, const std::vector<std::array<int, 2>>& edges);
// Unique undirected edges of a triangle list (each once, first < second), in a deterministic order.
std::vector<std::array<int, 2>> unique_edges(const std::vector<Tri>& faces, int num_vertices);

MeshStats mesh_stats(const Mesh& mesh, const Hierarchy& hierarchy);

// Translates the bounding-box centre to the origin and scales the farthest vertex to distance 1
// (Section VII-A of the paper).
void normalize_to_unit_sphere(Mesh& mesh);

}  // namespace hwm
