// Semiregular remeshing of a manifold triangle mesh (issue "remesher"): quadric simplification to a base
// mesh that keeps a MAPS-style map back onto the input (remesh/maps.h), J levels of 1-to-4 midpoint
// refinement of the base, every vertex placed on the input through the map, then a few passes of
// relaxation along the surface, coverage (vertices pulled onto input parts no vertex reached), local
// untangling (folded triangles relaxed), a greedy repair of the folds left and the raising of the angles below
// a floor. Vertices on the input's creases and boundary move along them; no move folds a triangle or takes
// an angle below the floor. The result passes the semiregular analysis with exactly J levels; the report
// says which quality targets it meets, level by level, and remesh_auto() searches the base size that meets
// them all. Details in docs/remesh.md.
#pragma once

#include <string>
#include <vector>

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
  // The targets the report is checked against (relative to the input's bounding-box diagonal).
  double max_hd = 0.01, max_rms = 0.0005;
  int max_flipped = 0;
};

// Throws InvalidParameter naming the option out of range (the levels, the base size, negative rounds).
void check_remesh_options(const RemeshOptions& o);

// One level of the output's hierarchy: the base (level 0) refined j times, at the output's positions of
// its vertices (the first vertices of the output).
struct LevelQuality {
  int level = 0, vertices = 0, faces = 0;
  double min_angle_deg = 0, max_aspect = 0;
  int flipped = 0;
};

struct RemeshTry {  // one base size tried by remesh_auto()
  int base_vertices = 0;  // asked for (the base may differ by a few)
  double hd_relative = 0, rms_relative = 0, min_angle_deg = 0, ms = 0;
  int flipped = 0;
  bool met = false;
};

struct RemeshReport {
  int base_vertices = 0, levels = 0, vertices = 0, faces = 0;
  double hd = 0, rms = 0, hd_relative = 0, rms_relative = 0;  // two-sided, relative to the input's bbox diagonal
  double min_angle_deg = 0, mean_min_angle_deg = 0;           // over triangles: smallest, and mean of each one's smallest
  double max_aspect = 0, mean_aspect = 0;                     // circumradius / (2 inradius): 1 for equilateral
  int flipped = 0;          // triangles whose normal opposes the nearest input face's
  double ms = 0;
  std::vector<LevelQuality> level_quality;  // levels 0 .. J (J: the output itself)
  std::vector<std::string> missed;          // the targets missed, in words ("HD 1.43% > 1%"); empty: all met
  std::vector<RemeshTry> tried;             // remesh_auto(): every size tried, in order
  bool targets_met() const { return missed.empty(); }
};

// Throws MeshError / ParameterError: more than one component, too few vertices for the base, levels out of range.
Mesh remesh(const Mesh& input, const RemeshOptions& o, RemeshReport* report = nullptr, Progress& progress = null_progress());

// Triangle quality and fold-over statistics against a reference surface (filled into `r`).
void remesh_quality(const Mesh& remeshed, const Mesh& reference, RemeshReport& r);
// The targets of `o` that `r` misses, in words.
std::vector<std::string> missed_targets(const RemeshReport& r, const RemeshOptions& o);

// `--base-vertices auto`: remeshes with o.base_vertices (the first size), then sizes `growth` times larger
// each, until one meets every target of `o`; stops before a try that would end past `budget_s` seconds
// (estimated from the last try) or reach the input's vertex count. Returns the first output that meets the
// targets, else the one that misses least (fewest targets, then the smallest HD); report->tried lists
// every try.
struct AutoBase {
  double growth = 1.5;
  double budget_s = 60;
};
Mesh remesh_auto(const Mesh& input, const RemeshOptions& o, const AutoBase& a, RemeshReport* report = nullptr,
                 Progress& progress = null_progress());

}  // namespace hwm
