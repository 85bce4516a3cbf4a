// Fragile watermark and authentication (Section VI, Algorithm 3, eqs. (4) to (9)): on every edge of level 1
// the acute angle theta between WCV and edge is quantised by M-symbol scalar Costa keeping its symbol
// (eqs. (4), (5)), the WCV is rotated in the plane of c and e, then the norm ratio r = |c| / |e| is
// quantised on the constrained codebook of the same symbol (eq. (6)). Dithers come from keyed lookup
// tables indexed by the local ratio gr_k (Fig. 5) with keyed scrambling of the value ranges; symbol
// mappings are keyed. Verification marks edges, then even vertices, then odd vertices (Section VI-B).
// Beyond the paper (docs/fragile.md): a storage tolerance that is part of the mark. From the tolerated vertex
// distortion Dis (the storage's error; the role of eqs. (8), (9)), each WCV is quantised in a frame of its
// edge (built from level-1 points and face winding, which the mark does not move) on a 3-D lattice of cells
// 12.5 Dis wide whose cells carry keyed symbols; the symbol expected of an edge is keyed by its gr value
// range. gr close to a range boundary and frames close to an orientation tie are read both ways. The
// verifier accepts a WCV only within its edge's own error bound of the codeword (sensitivity), and
// Dis over the lattice's unit is rounded up to a ladder of tolerance classes 2^(k/8), which a verifier told
// nothing finds by trying each (plain `hwm verify` on every storage option's output).
// fragile_geometry.cpp: tables, frames, local lengths, the lattice's reading; fragile_steps.cpp: steps, classes
// and storages; fragile_marker.cpp: the marker; fragile.cpp: verification and the per-vertex explanation;
// fragile_internal.h: what they share.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "keys/keys.h"
#include "schemes/marker.h"

namespace hwm {

// The storage the fragile mark is made to survive: an upper bound on the error per coordinate.
struct StorageSpec {
  enum class Kind { kDefault, kExact, kFloat32, kDigits, kDecimals };
  Kind kind = Kind::kDefault;
  int n = 0;  // significant digits (kDigits) or decimals (kDecimals)
};
// "default", "exact", "float32", "digits:N" (1..17), "decimals:N" (0..17); ParameterError naming `where`.
StorageSpec parse_storage(const std::string& text, const std::string& where);
std::string storage_name(const StorageSpec& s);
// The largest change of a coordinate that writing a mesh in that format makes, for coordinates up to
// max_abs_coordinate + 2 rms_size (the allowance for a translation before the file is stored); rms_size is
// the RMS distance of the points to their centroid. kDefault is 1.2e-6 rms_size whatever the pose: 6 decimals
// when rms_size >= 0.42 (a mesh in the unit sphere has about 0.5), float32 and 7 significant digits for
// coordinates up to 2.4 rms_size in the worst case (docs/fragile.md has what is measured beyond).
double storage_coordinate_error(const StorageSpec& s, double max_abs_coordinate, double rms_size);

// The steps actually used (after eqs. (8), (9) when a tolerance is given).
struct FragileSteps {
  double delta_theta = 0, delta_r = 0;  // degrees; ratio (the paper's scheme)
  double lattice_step =
      0;  // tolerant scheme: the lattice's cell, in units of the median local level-1 length
  double ratio_bin = 1.0 / 512;  // width of the gr value ranges of the dither tables
  double rho = 0;                // Dis / the median local level-1 length; 0: the paper's scheme
  double tolerance = 0;          // Dis at embedding (mesh units), informative
  double coordinate_error = 0;   // per-coordinate storage error behind Dis, informative
  std::string storage;           // what Dis was made for ("exact", "default", "tolerance", ...), informative
  // The tolerance class: rho is 2^(k / 8), the smallest such value at least the Dis asked over the unit (0:
  // not a class, the paper's steps or a file's). A verifier without parameters finds it by trying each class.
  int tolerance_class = 0;
  bool tolerant() const { return rho > 0; }
};

struct FragileOptions {
  int symbols = 32;           // M
  double delta_theta = 60;    // Delta_theta in degrees (the paper's scheme)
  double delta_r = 0.004;     // Delta_r (the paper's scheme)
  double alpha_theta = 0.80;  // alpha_theta, eq. (5)
  double alpha_r = 0.99;      // alpha_r
  // Dis (mesh units): the vertex distortion the mark must survive; when > 0 it replaces the storage bound.
  double tolerance = 0;
  StorageSpec storage;  // when tolerance is 0: Dis = sqrt(3) x the storage's error per coordinate
  bool paper = false;   // the paper's scheme: delta_theta and delta_r as given, nothing tolerated
  // Steps saved at embedding (--save-params): used exactly, nothing derived from the mesh.
  std::optional<FragileSteps> steps;
};

// The level-1 faces of each vertex in increasing order (compressed rows), which the local lengths merge per
// edge. They depend on the connectivity only, so fragile_steps can leave them for make_fragile_marker
// (embed_watermarks measures level 1 before and after marking).
struct LevelOneFaceLists {
  std::vector<int> first, star;
};

// The element of rank n / 2 of `values` (the one std::nth_element puts there; 0 when empty): the median of the
// local lengths that the lattice's unit is. Non-negative finite values are selected by their bit patterns (a
// fifth of nth_element's time), anything else as nth_element does; the same value either way.
double median_length(const std::vector<double>& values);

// The steps for `h`: the saved ones, the paper's, or derived from the tolerance. `precision` (significant
// digits of the output, 0 exact) adds its rounding to Dis at embedding. `stars`, when given, receives the
// face lists it measured with (left empty when the steps need no measurement).
FragileSteps fragile_steps(const Hierarchy& h, const FragileOptions& o, int precision = 0, LevelOneFaceLists* stars = nullptr);

// The marker, with the steps fragile_steps(h, o, precision) gives written to `steps` (embed_watermarks reports
// them), both from one measurement of level 1; embed_watermarks makes it once level 1 is final. `stars`, when
// given and not empty, are fragile_steps' face lists of this hierarchy.
std::unique_ptr<LevelMarker> make_fragile_marker(const Hierarchy& h, const Keys& keys, const FragileOptions& o,
                                                 int precision, FragileSteps& steps, const LevelOneFaceLists* stars = nullptr);

// Edges of a fragile marker whose codeword could not keep the whole tolerance (0 on every shared mesh).
int fragile_unguaranteed_edges(const LevelMarker& marker);
// Of those, the edges that carry no mark at all: a degenerate frame (a level-1 edge of zero length or its
// faces of zero area, as the output's precision can make two close level-1 points one). Such an edge always
// reads invalid, and so do the vertices it decides.
int fragile_unmarked_edges(const LevelMarker& marker);

struct FragileVerification {
  std::vector<std::uint8_t> edge_valid;    // per level-1 edge
  std::vector<std::uint8_t> vertex_valid;  // per vertex of the input, in file order
  int valid_edges = 0, invalid_edges = 0, valid_vertices = 0, invalid_vertices = 0;
  std::vector<int> invalid_vertex_ids;
  // Partial analysis (authenticate_fragile on a mesh that is not semiregular everywhere): vertices in no
  // intact 1-to-4 group are "structure lost", neither valid nor invalid (vertex_valid is 0 there).
  bool partial = false;
  int structure_lost_vertices = 0;
  std::vector<std::uint8_t> vertex_lost;
  FragileSteps steps;
  // Where the steps came from: "parameters" (saved steps), "paper", "exact", "derived" (from this mesh and the
  // options given), or "class" (the tolerance class that reads, found by trying every class).
  std::string steps_source;
  // Tolerant scheme: the cell is the step times this mesh's unit length times `scale`, 1 unless some edge
  // failed and a scale search from 0.5 to 2 (over `candidates` scales) found one that reads more edges
  // (crops, edits, or a tolerance re-derived other than the embedder's).
  double scale = 1;
  int candidates = 1;
  // Whether a fragile mark with this key reads here at all: at least 2 in M of the level-1 edges valid (a
  // wrong key, an unmarked mesh or a change of the whole surface reads about 1 in M or fewer).
  bool found = false;
};
// `precision`: the significant digits the embedding wrote (WatermarkParams::precision), part of the derived
// tolerance when no saved steps are given.
// `progress` is checked before each pass of the scale search (throws Cancelled when stopped).
FragileVerification verify_fragile(const Hierarchy& h, const Keys& keys, const FragileOptions& o,
                                   int precision = 0, const Progress& progress = null_progress());

// Why verification calls input vertex `vertex` valid, invalid or structure lost (the viewer's picking
// readout): the level-1 edges that decide it, as pairs of input vertex ids, and a sentence. `h` is the
// hierarchy `v` was verified on; on a partial analysis (v.partial) only the vertex's verdict is known.
struct FragileVertexReason {
  bool valid = false, lost = false;
  std::vector<std::array<int, 2>> failing_edges;  // level-1 edges read with another symbol than expected
  int deciding_edges = 0;                         // the level-1 edges whose validity decides the vertex
  std::string text;
};
FragileVertexReason explain_fragile_vertex(const Hierarchy& h, const FragileVerification& v, int vertex);

}  // namespace hwm
