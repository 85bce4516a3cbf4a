// What the fragile mark's files share (fragile_geometry.cpp, fragile_steps.cpp, fragile_marker.cpp,
// fragile.cpp), and nothing else includes: the keyed tables, the edge frames and local lengths, the lattice and
// its reading, the steps and tolerance classes.
#pragma once

#include <array>
#include <cstdint>
#include <numbers>
#include <vector>

#include "schemes/fragile.h"
#include "schemes/scalar_costa.h"

namespace hwm::fragile_detail {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Lookup tables on gr_k: value ranges of width 1/512 in the paper's scheme (gr is about 0.58 on equilateral
// triangles), wider with a tolerance; folded onto 1024 entries and scrambled by K_t_theta / K_t_r.
constexpr double kPaperRatioBin = 1.0 / 512.0;

constexpr double kTolerantRatioBin = 1.0 / 64.0;

constexpr int kTableSize = 1024;

// Tolerant scheme (docs/fragile.md): the safety factor on every bound, and the frame turn the cells leave
// room for (in units of Dis): |c| turn <= kTurnBudget.
constexpr double kSafety = 1.25;

constexpr double kTurnBudget = 3;

// The lattice's cell in units of Dis: half a cell covers the change of c (2 Dis) and the frame's turn
// (kTurnBudget Dis) with the safety factor.
constexpr double kCellPerDis = 2 * kSafety * (2 + kTurnBudget);

// Default storage error per coordinate, in units of the RMS distance S of the level-1 points to their
// centroid: 6 decimals for S >= 0.42, float32 and 7 significant digits for coordinates up to 2.4 S.
constexpr double kDefaultStorage = 1.2e-6;

struct Tables {
  std::vector<int> map_theta, map_r_inverse;  // l -> symbol for theta; symbol -> l for r
  std::vector<int> map_r;                     // l -> symbol for r (and for a lattice cell's residue)
  std::vector<int> scramble_theta, scramble_r;
  std::vector<double> dither_theta, dither_r;
  std::vector<int> expected;  // tolerant: per table entry, the symbol its edges carry
  std::vector<std::array<double, 3>>
      dither_cell;       // tolerant: per table entry, the lattice's dither (in cells)
  ScalarCosta theta, r;  // templates (dither set per edge)
};

Tables make_tables(const Keys& keys, int M, const FragileSteps& s);

// gr_k = |e| / (|l_1| + |l_2|), l_i the median of incident face i from its third vertex to e's midpoint.
double geometric_ratio(const Hierarchy& h, int e);

long long ratio_range(double gr, double bin_width);

int table_entry(const std::vector<int>& scramble, long long range);

// How far moves of up to Dis can take gr (tolerant scheme): |e| changes by 2 Dis, the midline sum by 4 Dis,
// that is 4 gr Dis / |e| of |e|; q = Dis / |e|.
double ratio_slack(double gr, double q);

struct EdgeFrame {
  Vec3 e_dir;  // unit edge direction, oriented so that c . e_dir >= 0
  Vec3 n_dir;  // unit vector perpendicular to e in the plane of c and e
  double len = 0, norm_c = 0, theta = 0, ratio = 0;
};

// The paper's primitives of edge e for WCV c: theta (degrees, acute) and r = |c| / |e|.
EdgeFrame frame(const Hierarchy& h, int e, const Vec3& c);

// Each vertex's faces in increasing order (compressed rows), so that the faces around an edge's two ends
// are a merge of two sorted lists, summed in increasing face order.
LevelOneFaceLists level_one_stars(const Hierarchy& h);

double face_perimeter(const Level& l, const Tri& t);

// Tolerant scheme: the local length of each edge, the mean edge length of the level-1 faces around both
// ends of e_k; their median is the lattice's unit (a size the mark does not change and crops barely move).
// `perimeters`, when given, receives each level-1 face's perimeter (as local_frame computes it); `stars`,
// when given, are level_one_stars(h).
std::vector<double> local_lengths(const Hierarchy& h, std::vector<double>* perimeters = nullptr,
                                  const LevelOneFaceLists* stars = nullptr);

// Tolerant scheme: an orthonormal frame of edge k from level-1 points and the faces' winding only (the mark
// moves neither, reordering and similarities keep both): t along e as the larger incident face winds it, n
// the incident faces' area-weighted normal made perpendicular to t, b = n x t. `turn` bounds the frame's
// rotation when every point moves by Dis = 1; `tie` and `tie_slack` (per unit Dis) tell how close the two
// faces' areas are, where storage could make the other face the larger and flip t and b.
struct LocalFrame {
  Vec3 t, b, n;
  double edge = 0, turn = INFINITY, tie = INFINITY, tie_slack = 0;
};

// `perimeters`, when given, holds every level-1 face's face_perimeter (the same values, computed once).
LocalFrame local_frame(const Hierarchy& h, int e, const std::vector<double>* perimeters = nullptr);

// The lattice residue pattern: codeword (i, j, k) carries residue (i + a j + b k) mod M, with a and b chosen
// so that the codewords of one residue are spread as evenly as the integer lattice allows (the longest
// shortest vector among 1 <= a, b <= 16).
struct ResiduePattern {
  long long a = 1, b = 1;
};

ResiduePattern residue_pattern(int M);

int residue(const ResiduePattern& p, int M, long long i, long long j, long long k);

// Coordinates of c in the local frame.
std::array<double, 3> local_coordinates(const LocalFrame& f, const Vec3& c);

struct SymbolReading {
  bool valid = false;
  int symbol = -1;
};

// The paper's scheme: theta's symbol must equal r's, both with the dithers of value range `range`.
SymbolReading read_paper(const Tables& t, double theta, double ratio, long long range);

// Dis in cells: the lattice step is kCellPerDis Dis (lattice_steps).
constexpr double kDisPerCell = 1.0 / kCellPerDis;

// The tolerant scheme: the symbol of the lattice cell holding v (in cells) must be the one expected in
// `range`, and v must lie within the edge's own error bound of the cell's centre, the codeword u that the
// embedder put there: moves of up to Dis change c by 2 Dis and turn the frame by turn Dis per unit
// of |c|, so v is at most kSafety (2 + |u| cell turn) Dis from u, Euclidean. `cell_turn` is the cell times
// the frame's turn (LocalFrame::turn); where the bound reaches half a cell (the codeword of an unguaranteed
// edge, |c| turn > kTurnBudget), the whole cell reads as before.
SymbolReading read_lattice(const Tables& t, const ResiduePattern& p, int M, const std::array<double, 3>& v,
                     long long range, double cell_turn);

// Sizes of level 1 that the mark does not change: the median local length (the lattice's unit), the RMS
// distance of the points to their centroid (the default storage error's scale), the largest coordinate.
struct LevelOneScale {
  double unit = 0, rms = 0, max_abs = 0;
};

LevelOneScale level_one_scale(const Hierarchy& h, const std::vector<double>& lengths);

void check_options(const FragileOptions& o);

void check_steps(const FragileSteps& s, int M);

FragileSteps paper_steps(const FragileOptions& o);

// Tolerance classes: the embedder rounds rho = Dis / unit up to the ladder 2^(k / 8), so that a
// verifier that knows nothing of the storage, the precision or the tolerance an output was made for finds its
// steps by trying each class (a wrong class's lattice reads about 1 edge in M). Rounding up costs at most
// 9% more fragile distortion and tolerates a little more. The classes run from 2^-56 to the largest below
// the 0.05 lattice_steps keeps.
constexpr int kClassesPerOctave = 8;

constexpr int kLowestClass = -56 * kClassesPerOctave;

constexpr int kHighestClass = -35;  // 2^(-35/8) = 0.048
// 2^(i / 8), i = 0..7, as exact constants (std::pow need not round alike on every machine).
constexpr double kEighthPowers[kClassesPerOctave] = {1.0,
                                                     1.0905077326652577,
                                                     1.189207115002721,
                                                     1.2968395546510096,
                                                     1.4142135623730951,
                                                     1.5422108254079407,
                                                     1.681792830507429,
                                                     1.8340080864093424};

double class_rho(int k);

// The smallest class whose rho is at least `rho` (clamped to the ladder).
int class_of(double rho);

// The tolerant steps for Dis over the unit length.
FragileSteps lattice_steps(double rho);

// One edge as the verifier sees it: coordinates in the frame (mesh units), the frame's tie, gr and |e|.
struct EdgeView {
  std::array<double, 3> v{};
  bool usable = false, near_tie_possible = false;
  double tie = 0, tie_slack = 0, gr = 0, length = 0, theta = 0, ratio = 0, turn = 0;
};

// Valid edges under tolerant steps `s` with the cell `cell` (mesh units); `limit` skips edges more than that
// many cells of `limit_cell` from the origin (the coarse passes of the scale search use a fixed subset);
// `valid` receives the per-edge result.
int count_lattice(const Tables& t, const ResiduePattern& p, int M, const FragileSteps& s, double cell, double dis,
                  const std::vector<EdgeView>& edges, double limit, double limit_cell,
                  std::vector<std::uint8_t>* valid, bool strict = false);

// fragile_steps for level-1 sizes already measured.
FragileSteps resolve_steps(const LevelOneScale& sc, const FragileOptions& o, int precision);

}  // namespace hwm::fragile_detail
