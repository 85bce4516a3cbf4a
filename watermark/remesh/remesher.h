// Semiregular remeshing of a manifold triangle mesh (issue "remesher"): quadric simplification to a base
// mesh that keeps a MAPS-style map back onto the input (remesh/maps.h), J levels of 1-to-4 midpoint
// refinement of the base, every vertex placed on the input through the map, then a few passes of
// relaxation along the surface, coverage (vertices pulled onto input parts no vertex reached), local
// untangling (folded triangles relaxed) and a greedy repair of the folds left. The result passes the semiregular analysis with exactly J levels. Details in docs/remesh.md.
#pragma once

#include "core/mesh.h"
#include "core/progress.h"

namespace hwm {

struct RemeshOptions {
  int base_vertices = 200;
  int levels = 4;           // J
  int passes = 3;           // relaxation, coverage, untangling and repair, after the mapping
  int relax_rounds = 25;    // tangential relaxation of every vertex off the features, per pass
  int coverage_rounds = 8;  // coverage moves per pass
  int iterations = 40;      // untangling rounds per pass (at most; they stop when nothing is folded)
  int repair_rounds = 20;   // then greedy fold repair rounds per pass (at most)
  double coverage = 0.5;    // step towards the centroid of the uncovered input samples a vertex owns
  double relaxation = 0.5;  // untangling step towards the mean of the neighbours, along the surface
  double min_angle_deg = 1;  // the floor: no move takes a triangle's smallest angle below it (target too)
  int angle_rounds = 10;     // rounds of moves that raise the triangles still below it, per pass
};

// Throws InvalidParameter naming the option out of range (the levels, the base size, negative rounds).
void check_remesh_options(const RemeshOptions& o);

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
