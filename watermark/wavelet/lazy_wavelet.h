// The lazy wavelet of semiregular triangle meshes (Section II, Fig. 1 of the paper): detection of 1-to-4
// subdivision connectivity, analysis into a base mesh plus one wavelet coefficient vector (WCV) per coarse
// edge and level, c = v_odd - (v_a + v_b) / 2, and its exact inverse (synthesis). Level j is the mesh
// after j decompositions: level 0 is the input, level J the base mesh; details[j] holds the WCVs attached
// to the edges of level j. See docs/wavelet.md for the canonical choice on all-regular meshes.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"
#include "core/topology.h"

namespace hwm {

struct Level {
  std::vector<Vec3> points;
  std::vector<Tri> faces;
};

// One decomposition step, from level j - 1 (fine) to level j (coarse).
struct DetailLevel {
  std::vector<int> even;                     // coarse vertex -> its index in the fine level
  std::vector<std::array<int, 2>> edges;     // coarse edges (coarse vertex indices, first < second)
  std::vector<int> odd;                      // per coarse edge: the fine vertex predicted from its midpoint
  std::vector<std::array<int, 2>> edge_faces;  // coarse faces on either side of each edge (-1: boundary)
  std::vector<Vec3> wcv;                     // wavelet coefficient vectors, one per coarse edge
  // Rounding correction so that unmodified coefficients synthesise bit for bit: the fine point is
  // (midpoint + wcv) + residual. set_wcv() clears it; it is zero for nearly every edge.
  std::vector<Vec3> residual;
};

struct AnalysisOptions {
  int max_levels = -1;  // stop after this many decompositions (-1: as many as the connectivity allows)
};

class Hierarchy {
 public:
  std::vector<Level> levels;         // levels[0] = input, levels[J] = base mesh
  std::vector<DetailLevel> details;  // details[j], j = 1..J (details[0] is empty)
  // Why the analysis stopped after J levels: the first offending element of level J + 1, or the limit.
  std::string stop_reason;
  // Number of odd vertices whose rounding needed a residual (reported, normally 0 or a handful).
  int residual_count = 0;
  // Per level j >= 1: relative energy gap between the chosen decomposition and the runner-up when no
  // extraordinary vertex pinned it (infinity when pinned). A tiny gap means the level's structure is
  // ambiguous: a mark at that level could change which decomposition an extractor picks.
  std::vector<double> choice_gap;
  static constexpr double kAmbiguousGap = 1e-3;
  // Level 0's opposite half-edges (half-edge 3 f + i of levels[0].faces, -1 on the boundary), as the analysis
  // found them: the smoothed robust primitive takes its rings from them instead of building the input's
  // connectivity a second time. Empty in a hierarchy made otherwise (users then build it).
  std::vector<int> opposites;
  // Level 0's outgoing half-edge per vertex as Topology::out gives it, when the caller's validation left it
  // (hwm embed): level0_topology then takes it instead of deriving it. Empty otherwise.
  std::vector<int> outgoing;

  int num_levels() const { return static_cast<int>(levels.size()) - 1; }
  int coarsest() const { return num_levels(); }

  // Replaces the WCV of `edge` at `level` (1..J); the next synthesis uses exactly midpoint + c.
  void set_wcv(int level, int edge, const Vec3& c) {
    details[level].wcv[edge] = c;
    details[level].residual[edge] = Vec3{};
  }
  // Rebuilds the points of levels to .. from - 1 from the points of level `from` and the details.
  void synthesize(int from, int to = 0);
  // Synthesises a single step, level j -> level j - 1.
  void synthesize_step(int j);
  // Only some points of level j - 1, as synthesize_step(j) writes them: `even` indexes details[j].even, `odd`
  // the edges of details[j]; the other points of level j - 1 are left as they are.
  void synthesize_points(int j, const std::vector<int>& even, const std::vector<int>& odd);
  // The same decomposition applied to other points of the input's connectivity (an attacked copy, say):
  // level 0 becomes `points`, every coarser level takes its even vertices' points and every WCV is
  // recomputed as v_odd - midpoint (residuals cleared). Throws ParameterError on a size mismatch.
  void reanalyze(std::vector<Vec3> points);

  Mesh mesh(int level) const;

  // Keeps levels 0 .. J only: the hierarchy an analysis stopped at J gives (levels are found finest first, so
  // the coarser ones never change the finer ones; a test checks it against analyze with max_levels = J).
  void truncate(int J);
};

// Analyses `mesh` (which validate_mesh accepted) into its multiresolution hierarchy. J may be 0: the
// mesh has no subdivision connectivity, and stop_reason says why. Never throws on non-semiregular input.
// `opposites`, when given, is the opposite half-edge table that validation built for mesh.faces
// (validate_mesh's, or ReadOptions::opposites'): it is taken instead of being built again.
Hierarchy analyze(const Mesh& mesh, const AnalysisOptions& options = {}, Progress& progress = null_progress(),
                  std::vector<int> opposites = {});

// The same, moving the mesh's points and faces into level 0 instead of copying them (a command that has no
// further use for them saves their memory; the mesh keeps its colours).
Hierarchy analyze(Mesh&& mesh, const AnalysisOptions& options = {}, Progress& progress = null_progress(),
                  std::vector<int> opposites = {});

// As analyze(), but throws NotSemiregularError naming `name` unless at least `min_levels` levels exist.
Hierarchy analyze_semiregular(const Mesh& mesh, const std::string& name, int min_levels = 1,
                              const AnalysisOptions& options = {}, Progress& progress = null_progress(),
                              std::vector<int> opposites = {});
Hierarchy analyze_semiregular(Mesh&& mesh, const std::string& name, int min_levels = 1,
                              const AnalysisOptions& options = {}, Progress& progress = null_progress(),
                              std::vector<int> opposites = {});

// Whether `mesh` is a valid mesh with at least one level: the test that picks a glTF file's primitive
// (ReadOptions::primitive_filter; every reader of the app passes it).
bool has_semiregular_levels(const Mesh& mesh);

// Where the mesh as a whole has no level and holds several connected components (a scene that another tool
// merged into one file: the marked model beside a floor, a box, a second part), the analysis of its largest
// component that has one; J = 0 when none has. `component` receives that component's vertices (the mesh's
// indices, in the order of the hierarchy's level 0) and `components` the number of components.
Hierarchy analyze_largest_component(const Mesh& mesh, const AnalysisOptions& options, std::vector<int>& component,
                                    int& components);

// Level 0's connectivity: over the kept opposite table when the hierarchy has one (borrowed: `h` must outlive
// the result), else built from level 0's faces.
Topology level0_topology(const Hierarchy& h);

// Predicted odd point of edge e of level j from the current points of level j.
inline Vec3 predicted(const Hierarchy& h, int j, int e) {
  const auto& ed = h.details[j].edges[e];
  return midpoint(h.levels[j].points[ed[0]], h.levels[j].points[ed[1]]);
}

}  // namespace hwm
