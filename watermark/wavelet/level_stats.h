// Whole-mesh statistics with the per-level summary of the lazy-wavelet hierarchy, for `hwm info` and the
// viewer's info panel: counts, topology (boundary loops, components, genus), bounding box, levels J and the
// base mesh's valences. Beside the wavelet, so that core/ stays free of it.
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

MeshStats mesh_stats(const Mesh& mesh, const Hierarchy& hierarchy);

// Where an input vertex sits in the hierarchy: the coarsest level it belongs to (J: a base vertex), and for
// every other vertex the WCV that places it, the one of edge `wcv_edge` of level `wcv_level` = level + 1
// (its odd point). The viewer's picking readout.
struct VertexPlace {
  int level = 0;
  int wcv_level = -1, wcv_edge = -1;  // -1 for base vertices
};
std::vector<VertexPlace> vertex_places(const Hierarchy& hierarchy);

}  // namespace hwm
