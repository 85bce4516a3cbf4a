// Mesh measures that need nothing but the mesh: mean edge length, the unique edges, and the normalisation
// into the unit sphere. The statistics with the wavelet's per-level summary live beside the wavelet
// (wavelet/level_stats.h), so that core/ includes nothing above it.
#pragma once

#include <vector>

#include "core/mesh.h"

namespace hwm {

double mean_edge_length(const std::vector<Vec3>& points, const std::vector<std::array<int, 2>>& edges);
// The mean distance from the points to their centroid (the scale of the noise attacks, Section VII-B, and of
// the coded high-capacity mark's step); 0 for no points.
double mean_distance_to_center(const std::vector<Vec3>& points);
// Unique undirected edges of a triangle list (each once, first < second), in a deterministic order.
std::vector<std::array<int, 2>> unique_edges(const std::vector<Tri>& faces, int num_vertices);

// Translates the bounding-box centre to the origin and scales the farthest vertex to distance 1
// (Section VII-A of the paper).
void normalize_to_unit_sphere(Mesh& mesh);

}  // namespace hwm
