// Blind robust watermark (Section IV, Algorithm 1, eqs. (1) and (2)): the coarsest level's WCVs carry the
// payload by 2-symbol scalar Costa quantisation with step Delta_rob = l_av / epsilon_rob, keyed dither
// U(-Delta/4, Delta/4) from K_rob and compensation alpha_rob. The paper's scheme (--paper: edges by
// descending length, the payload repeated over groups of R edges, a majority vote) is one mode; by default
// the edges follow a traversal of the coarse mesh from a seed edge (topology synchronisation), the
// primitive is the norm of a smoothed WCV, the payload travels in a frame under a check or a convolutional
// code whose bits are interleaved over the surface by keyed permutations, and extraction soft-decodes over
// every synchronisation and smoothing hypothesis (docs/robust_sync.md). Informed extraction reads the same
// plan on a suspect resampled at the reference's vertices (docs/informed.md).
// robust.cpp: mode names, codes, the plan and the marker; robust_extract.cpp: blind extraction;
// robust_informed.cpp: the informed reading.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "core/progress.h"
#include "keys/keys.h"
#include "schemes/edge_order.h"
#include "schemes/marker.h"
#include "schemes/payload.h"
#include "schemes/robust_primitive.h"
#include "schemes/scalar_costa.h"

namespace hwm {

struct RobustOptions {
  double epsilon = 19;  // epsilon_rob: Delta_rob = l_av / epsilon_rob (Algorithm 1 step 3)
  double alpha = 0.5;   // alpha_rob, eq. (2); 0.5 gives perfect security
  int max_edges = 0;    // use at most this many of the longest edges (0: all; the paper used 64 on Feline)
  // Beyond the paper (docs/robust_sync.md). kLength is the paper's synchronisation (edges by descending
  // length); kTopology orders the edges by a traversal of the coarse mesh from a seed edge, trying the
  // `seed_candidates` longest edges in both directions at extraction.
  enum class Sync { kLength, kTopology };
  Sync sync = Sync::kTopology;  // the default since the evaluation (docs/robust_sync.md); kLength is the paper's
  // kCheck: payload + 40-bit keyed check, repeated, soft-decoded; kConv: the same message through the K = 7
  // rate 1/2 convolutional code (punctured to rate 2/3 where it does not fit) and a soft-decision Viterbi
  // decoder. Both report whether the payload is intact. kAuto (the default) takes kConv when the marked edges
  // hold two copies of the coded bits, or one where the smoothed primitive averages over at least
  // kOneCopyRings rings (J >= 4), and kNone otherwise (choose_robust_code); extraction makes the same choice
  // from the same mesh. Every mode marks the paper's number of edges, the usable ones in whole groups of R,
  // so that all spend the same embedding distortion.
  enum class Ecc { kNone, kCheck, kConv, kAuto };
  Ecc ecc = Ecc::kAuto;
  bool soft = true;        // combine repetitions by signed distances instead of the paper's majority vote
  int seed_candidates = 4;
  // kNorm: the paper's primitive, |c|. kSmoothed (the default since the evaluation, docs/robust_sync.md):
  // |cbar|, c with its three points replaced by the means of the dense vertices within `rings` rings
  // (schemes/robust_primitive.h; -1: auto_smoothing_rings(J), which is 0, so |c|, below J = 4); Delta_rob is
  // then scaled by the mean gain so that the moves of the WCVs, and so the distortion, stay those of |c|.
  enum class Primitive { kNorm, kSmoothed };
  Primitive primitive = Primitive::kSmoothed;
  int rings = -1;
  // Extraction only: when the payload carries a check (ecc check or conv) and does not verify, also try the
  // mesh with 1, 2, ... `unsmooth` iterations of Laplacian smoothing (uniform weights, `unsmooth_lambda`)
  // undone, keeping the first whose payload verifies (RobustExtraction::smoothing_undone). 0: off (the
  // paper's scheme). Nothing changes at embedding. docs/robust_sync.md.
  int unsmooth = 50;
  double unsmooth_lambda = 0.10;
  // Not a parameter: set by the caller for a robust frame (payload.h), which is found by its check. Where kAuto
  // would give kNone (two copies of the code do not fit and the primitive is not smoothed), one copy of the
  // code is used where it fits, so that the frame keeps its check (choose_robust_code).
  bool framed = false;
};

const char* sync_name(RobustOptions::Sync s);
// "length sync, majority vote (paper)", "topology sync, soft decoding", "topology sync, convolutional code".
std::string robust_mode_name(const RobustOptions& o);
inline bool is_paper_mode(const RobustOptions& o) {
  return o.sync == RobustOptions::Sync::kLength && o.ecc == RobustOptions::Ecc::kNone && !o.soft &&
         o.primitive == RobustOptions::Primitive::kNorm && o.unsmooth == 0;
}
const char* primitive_name(RobustOptions::Primitive p);  // norm, smoothed
const char* ecc_name(RobustOptions::Ecc e);  // none, check, conv, auto
// The code kAuto resolves to for `marked` edges, R = `bits` and a smoothed primitive of `rings` rings (0: the
// norm). One copy of the code suffices where the smoothed primitive leaves few raw errors (docs/robust_sync.md).
constexpr int kOneCopyRings = 3;
// The code a plan uses: kAuto resolved, and whether the convolutional code is punctured to rate 2/3.
// kAuto takes the rate 1/2 code where the marked edges hold two copies of it (440 for R = 64), or one copy
// (220) with the smoothed primitive over kOneCopyRings rings or more; else the punctured code under the same
// two rules (330, 165); else kNone. An explicit kConv is punctured only where the rate 1/2 code does not fit.
struct RobustCode {
  RobustOptions::Ecc ecc = RobustOptions::Ecc::kNone;
  bool punctured = false;
};
// `need_check`: a frame's rule (RobustOptions::framed): one copy of the code where kAuto would give kNone.
RobustCode choose_robust_code(RobustOptions::Ecc e, int marked, int bits, int rings = 0, bool need_check = false);
// The paper's payload length, whose whole groups a code's edges come in.
constexpr int kPaperRobustBits = 64;
// The code for `usable` edges and the edges it marks (`used`): with a code, the usable edges in whole groups
// of `bits` or of kPaperRobustBits, whichever leaves more; without, in whole groups of `bits` (the paper's
// repetition).
RobustCode robust_code_for(RobustOptions::Ecc e, int usable, int bits, int rings, int* used, bool need_check = false);
// Whether `bits` payload bits fit the robust mark at `level` of `h` (read as if the analysis stopped there):
// enough usable edges for the coded symbols, and a decomposition no mark can make ambiguous; `checked`: and
// a code with its keyed check (a robust frame is found by its check, payload.h).
bool robust_fits(const Hierarchy& h, int level, int bits, const RobustOptions& o, bool checked = false);
RobustOptions::Ecc resolve_ecc(RobustOptions::Ecc e, int marked, int bits, int rings = 0);
// The paper's scheme: length sync, no code, majority vote.
RobustOptions paper_robust_mode(RobustOptions o);

struct RobustPlan {
  int level = 0;
  int bits = 0;         // R
  int edges = 0;        // N_J
  int used = 0;         // edges carrying the mark: the usable ones in whole groups of R
  int repetitions = 0;
  double l_av = 0, delta = 0;
  std::vector<int> order;          // edges in synchronisation order (descending length, or the traversal)
  std::vector<ScalarCosta> quantizer;  // per rank
  std::vector<std::uint8_t> scramble;  // per rank: keyed bit XORed with the payload bit
  int symbols = 0;       // distinct embedded symbols: R, or the coded length with ecc
  // Per rank: the symbol it carries. With a check (ecc check or conv), a keyed permutation of the ranks taken
  // mod `symbols`, then through a keyed permutation of the symbols (so that those with one copy fewer are
  // scattered over the codeword, not its end), so that the copies of every coded bit lie scattered over the surface and a crop or a hole
  // erases scattered bits that the decoder fills, not a run of them (two copies of the code lost a
  // 50% crop when copy k held ranks k n .. (k + 1) n - 1 of the traversal); else i mod symbols (the paper).
  std::vector<int> slot;
  RobustOptions::Ecc ecc = RobustOptions::Ecc::kNone;
  bool punctured = false;  // kConv at rate 2/3 (choose_robust_code)
  int seed = -1;         // topology sync: seed edge and direction
  bool seed_reversed = false;
  int usable = 0;                   // edges that may carry the mark (the cap applied)
  std::vector<int> length_order;    // edges by descending length (the paper's order; seed candidates)
  Key32 check_key{};     // K_rob, for the code's keyed check
  std::shared_ptr<const SmoothedPrimitive> smooth;  // the smoothed primitive, when used (rings > 0)
};

// Throws ParameterError when R bits (or the coded bits) do not fit or the parameters are out of range.
// `seed_candidate` (topology sync): which of the longest edges seeds the traversal; `direction` -1 for the
// embedding's canonical direction, 0 or 1 to force one.
// `traversals`, when given, serves the traversal orders (the same connectivity as `h`).
RobustPlan plan_robust(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o, int seed_candidate = 0,
                       int direction = -1, std::shared_ptr<const SmoothedPrimitive> smooth = nullptr,
                       TraversalCache* traversals = nullptr);
// Topology sync: orders the plan's edges by the traversal from the `seed_candidate`-th longest edge (direction
// as for plan_robust); the dithers and scrambling stay, since they belong to ranks, not to edges.
void set_traversal_order(RobustPlan& p, const Hierarchy& h, int seed_candidate, int direction,
                         TraversalCache* traversals = nullptr);

// The chance that an extraction which decoded `hypotheses` hypotheses reports an intact payload with a wrong
// key or on an unmarked mesh: each hypothesis is one try of the 40-bit keyed check, so the union bound is
// hypotheses x 2^-40 (docs/robust_sync.md). At most 1e-9 for one payload length at one J with every setting the
// parameter table accepts; a search over J and the frame's sizes adds up each one's hypotheses.
double robust_false_positive_bound(int hypotheses);

// The marker for a plan made by plan_robust with payload.size() bits.
std::unique_ptr<LevelMarker> make_robust_marker(RobustPlan plan, const Bits& payload, double alpha);

struct RobustExtraction {
  Bits bits;
  std::vector<double> margins;     // per bit: (agreeing - disagreeing votes) / repetitions, in [0, 1]
  std::vector<double> soft;        // per bit: mean signed distance to the boundary / (Delta / 4), + for 1
  int repetitions = 0, edges_used = 0;
  double delta = 0;
  std::optional<double> correlation, ber;  // with an expected payload
  bool checked = false;  // ecc: the payload carries a keyed check
  bool intact = false;   // ecc: the check matches
  double score = 0;      // detection score in [-1, 1] (soft agreement; for the ROC analysis)
  // Of every pair of edges that carry the same coded bit and were both read, the fraction whose symbols agree
  // (about 1/2 where there is no mark, near 1 on the mark; copy_pairs 0 with one copy): a statistic of the
  // repetition alone, which no check enters (the informed route's screen of a surface of revolution's turns).
  double copy_agreement = 0;
  int copy_pairs = 0;
  int seed_candidate = -1;
  int smoothing_undone = 0;  // smoothing iterations undone before the payload verified (RobustOptions::unsmooth)
  // Informed extraction (extract_robust_informed): marked edges whose primitive touches an erased vertex, and
  // the payload bits that at least one edge read (all of them for the blind path and with the code).
  int erased_edges = 0;
  int bits_read = 0;
  std::vector<std::uint8_t> bit_read;  // per payload bit, 1 when some edge read it (empty: all, as with the code)
  int hypotheses = 0;  // geometries x synchronisation hypotheses decoded (for the false-positive bound)
  // Read framed (payload.h): the frame's length (0: read unframed, at the paper's fixed length or
  // --robust-bits), whether the header says text, and why an intact check's frame does not unframe (a false
  // positive the header caught). `bits` is then the payload; margins and soft stay per frame bit.
  int frame_bits = 0;
  bool text = false;
  std::string frame_problem;
  bool punctured = false;  // the code was read at rate 2/3
};

// Blind extraction with each of `keys` (a false-positive trial, hwm fp-trial): the same reading as
// extract_robust with that key, every hypothesis included, with the geometries of the smoothing hypotheses
// computed once for all the keys.
// `progress` is checked before each smoothing hypothesis (throws Cancelled when stopped).
std::vector<RobustExtraction> extract_robust_keys(const Hierarchy& h, int bits, const std::vector<Keys>& keys,
                                                  const RobustOptions& o, const Progress& progress = null_progress());
RobustExtraction extract_robust(const Hierarchy& h, int bits, const Keys& keys, const RobustOptions& o,
                                const std::optional<Bits>& expected = std::nullopt,
                                const Progress& progress = null_progress());
// The frame lengths a framed robust payload can have on `h` (read at its coarsest level): the one of
// `expected` when given, else every frame size that fits (robust_fits). Empty when none fits.
std::vector<int> robust_frame_lengths(const Hierarchy& h, const RobustOptions& o,
                                      const std::optional<Bits>& expected = std::nullopt);
// One reading out of the per-length readings of a framed payload: the one whose check verified (else the
// best score), unframed, with the hypotheses of every length summed; with `expected`, the correlation and BER
// of its payload bits (those some edge read) against it.
RobustExtraction finish_framed_reading(std::vector<RobustExtraction> per_length, const std::vector<int>& lengths,
                                       const std::optional<Bits>& expected);
// The same key read with each payload length of `lengths` (the robust frame's sizes, payload.h), each
// geometry computed once for all of them; the search stops at the first length whose check verifies (only
// one can be the mark). Every length must fit (robust_fits); the result is per length, in order, with the
// hypotheses each decoded.
std::vector<RobustExtraction> extract_robust_lengths(const Hierarchy& h, const std::vector<int>& lengths,
                                                     const Keys& keys, const RobustOptions& o,
                                                     const Progress& progress = null_progress());

// Informed extraction (docs/informed.md): `reference` is the owner's semiregular mesh (the original or its
// watermarked copy, analysed as at embedding), `points` the suspect's surface resampled at its vertices, and
// `erased` flags the vertices where the suspect has no surface. The plan (synchronisation, dithers, Delta)
// comes from the reference, whose coarsest level no mark moves, so the embedding's own order is used and no
// synchronisation hypothesis is tried. Only the offsets of `points` along the reference's vertex normals are
// used: the move of every coarsest WCV along its primitive's direction is fitted to them (wavelet/hat_fit.h)
// and the mark is read on the reference moved by the fitted moves. An edge whose hat is not observed on half
// its weight is an erasure: it contributes nothing to the vote or to the soft decoder. The smoothing
// hypotheses apply as blind, to the fitted points.
RobustExtraction extract_robust_informed(const Hierarchy& reference, const std::vector<Vec3>& points,
                                         const std::vector<std::uint8_t>& erased, int bits, const Keys& keys,
                                         const RobustOptions& o, const std::optional<Bits>& expected = std::nullopt);
// The same in two steps: the fit depends on no key, so many keys can be tried on one reading.
struct InformedReading {
  std::vector<Vec3> points;                 // the reference's dense points moved by the fitted moves
  std::vector<std::uint8_t> erased_edges;   // per coarsest edge
  double residual_rms = 0;                  // normal offsets the fitted moves do not explain
  std::shared_ptr<const SmoothedPrimitive> smooth;
  std::vector<double> values;               // the primitive per coarsest edge, read on `points`
};
// How the moves are fitted (wavelet/hat_fit.h): `robust_passes` reweighting passes (Huber), and
// nuisance terms for the mean curvature smoothed over each of `curvature_scales` passes of neighbour
// averaging (ascending), plus a constant, when that list is not empty.
struct FitVariant {
  int robust_passes = 0;
  std::vector<int> curvature_scales;
};
// The variants the informed route reads, in order, until one verifies; each counts in the bound. Chosen on
// other tools' operators (docs/informed.md): the robust fit with the curvature over 5 passes read a voxel
// remesh at 0.5%, a clustering at 1% and a collapse to 10% that the plain fit did not; the plain fit read
// cases it missed; three scales at once read a 0.5% voxel remesh the others missed.
inline const std::vector<FitVariant>& informed_fit_variants() {
  static const std::vector<FitVariant> v{{2, {5}}, {0, {}}, {2, {0, 5, 20}}};
  return v;
}
InformedReading fit_informed_reading(const Hierarchy& reference, const std::vector<Vec3>& points,
                                     const std::vector<std::uint8_t>& erased, const RobustOptions& o,
                                     const FitVariant& variant = {});
RobustExtraction extract_robust_informed(const Hierarchy& reference, const InformedReading& reading, int bits,
                                         const Keys& keys, const RobustOptions& o,
                                         const std::optional<Bits>& expected = std::nullopt);


}  // namespace hwm
