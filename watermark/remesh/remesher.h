// Semiregular remeshing of a manifold triangle mesh (issue "remesher"): quadric simplification to a base
// mesh (OpenMesh decimater, topology kept), then J levels of 1-to-4 midpoint refinement; after each level
// every vertex is optimised against the input surface by a two-sided fit: it moves towards its closest point on
// the input and towards the centroid of the input samples whose closest remesh point it owns (so thin parts
// that the base cut off are grown back), with tangential relaxation for well-shaped triangles and a fold-over
// guard. The result passes the semiregular analysis with exactly J levels. Details in docs/remesh.md.
#pragma once

#include "core/mesh.h"
#include "core/progress.h"

namespace hwm {

struct RemeshOptions {
  int base_vertices = 200;
  int levels = 4;          // J
  int iterations = 10;     // fitting iterations per level (twice as many on the base)
  double coverage = 0.5;   // weight of the input-sample centroid against the closest point
  double relaxation = 0.5; // tangential Laplacian step
};

struct RemeshReport {
  int base_vertices = 0, levels = 0, vertices = 0, faces = 0;
  double hd = 0, rms = 0, hd_relative = 0, rms_relative = 0;  // two-sided, relative to the input's bbox diagonal
  double min_angle_deg = 0, mean_min_angle_deg = 0;           // over triangles: smallest, and mean of each one's smallest
  double max_aspect = 0, mean_aspect = 0;                     // circumradius / (2 inradius): 1 for equilateral
  int flipped = 0;          // triangles whose normal opposes the nearest input face's
  double ms = 0;
};

// Throws MeshError / ParameterError: more than one component, too few vertices for the base, levels out of range.
Mesh remesh(const Mesh& input, const RemeshOptions& o, RemeshReport* report = nullptr, Progress& progress = null_progress());

// Triangle quality and fold-over statistics against a reference surface (filled into `r`).
void remesh_quality(const Mesh& remeshed, const Mesh& reference, RemeshReport& r);

}  // namespace hwm
