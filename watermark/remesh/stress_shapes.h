// The remesher's stress catalogue (docs/remesh.md): generated shapes of the kinds that break remeshers, made
// here from nothing but their formulas, so that the tests, `hwm stress-shapes` and the benchmark sweep the
// same inputs on any machine. Implicit shapes (smooth unions of capsules, ellipsoids and cones, a plate with
// holes) are polygonised by marching tetrahedra on a Kuhn-split grid and decimated to their size; the others
// (a star prism with sharp creases, an open tube with four boundary loops, a sliver-triangulated ellipsoid, a
// cube-sphere whose vertex density varies 100x) are built as parametric grids. Every shape is one closed or
// open manifold component, deterministic bit for bit (no randomness, no threads in the construction).
#pragma once

#include <string>
#include <vector>

#include "core/mesh.h"

namespace hwm {

struct StressShape {
  std::string name;     // file stem: quadruped, hand, figure, spikes, creases, genus5, open_tube, slivers, density
  std::string kind;     // what it stresses, in words
  bool held_out;        // never used to tune the remesher (docs/remesh.md says which)
};

// The catalogue, in a fixed order.
const std::vector<StressShape>& stress_shapes();

// Builds one shape by name (throws InvalidParameter naming the known ones otherwise), normalised into the
// unit sphere. `vertices` > 0 decimates an implicit shape to that many instead of its catalogue size (up to
// what its polygonisation holds; the parametric shapes keep theirs), for the benchmark's larger inputs.
Mesh make_stress_shape(const std::string& name, int vertices = 0);

}  // namespace hwm
