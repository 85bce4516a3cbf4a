// hwm's coded high-capacity mark (the default; --paper keeps Section V's permutation code, high_capacity.h):
// error correction for what pipelines do to positions (docs/high_capacity.md).
// - Synchronisation by connectivity: the edges of level H in the order of a face traversal (edge_order.h)
//   from a seed half-edge, the subdivision at level H of one of the longest base edges (tried at extraction,
//   both ways round, as the robust mark's seeds), so noise and quantisation cannot reorder them.
// - Modulation: 2^m-ary dither modulation of the WCV's component along its edge (the paper's Section V remark
//   on the WCV's other degrees of freedom): c . u - t = v step / 2^m (mod step), u the edge's direction at
//   level H (turned by the traversal, which connectivity alone decides), t a keyed dither per edge, step =
//   the mean centroid distance of level H x one of 64 fractions (kCodedTopStep x 2^(-k/8)); the component
//   moves a fraction (the compensation, 0.55 to 1, which the model chooses) of the way to the nearest such
//   value (at most step / 2), the rest left as self-noise. The odd point slides along its edge's chord, nearly
//   parallel to the surface, where moving the norm (the paper's primitive) pushes it off; the finer WCVs are
//   turned so that the finer points, and the details they carry, stay where they were.
// - Frame: the payload and a 64-bit keyed BLAKE2b check (of the length and the payload), cut into
//   Reed-Solomon codewords of at most 223 + 32 bytes (libfec), interleaved byte by byte; a header (the
//   length and the step's index) on its own slots, through the convolutional code.
// - Inner code: where it fits, the bytes go through the K = 7, rate 1/2 convolutional code (robust_coding.h)
//   on binary symbols, decoded by the soft Viterbi decoder (the CCSDS concatenation); else the RS bytes go as
//   Gray-coded symbols of m = 1 to 4 bits, the smallest m that fits.
// - Interleaving and repetition: every edge of the level is a slot; a keyed permutation maps slots to the
//   traversal, slot k carrying symbol k mod S, so each symbol has copies spread over the surface; the shorter
//   the payload, the more copies.
// - Soft decoding: each symbol from the phasor sum of its copies' residues (their circular mean): the soft
//   values of the Viterbi decoder, or (without it) a symbol and its reliability, the least reliable bytes
//   erased for the RS decoder.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "keys/keys.h"
#include "schemes/marker.h"
#include "schemes/payload.h"

namespace hwm {

class TraversalCache;

// How the frame of an L-byte payload lies on the N coefficients of level H.
struct CodedLayout {
  int coefficients = 0;  // N: the edges of level H
  int header_slots = 0;  // 16 x header copies
  int payload_bytes = 0;
  bool convolutional = false;   // the inner K = 7 code on binary symbols
  int symbol_bits = 0;          // m, 1 to 4 (1 with the inner code)
  std::vector<int> data_bytes;  // frame bytes per RS codeword (each adds kCodedParity)
  int coded_bytes = 0;
  int symbols = 0;  // S per copy: 2 (8 coded_bytes + 6) with the inner code, else ceil(8 coded_bytes / m)
  int min_copies = 0;
  int step_index = 0;  // the step of every slot: the top step x 2^(-index / 8) (the header says which)
  // The fraction of the way to its lattice point that each payload slot moves (distortion compensation, as
  // in Chen and Wornell's DC-QIM): the rest stays as self-noise, uniform over (1 - compensation) of the step,
  // which the model counts. The extractor needs none of it; the header's slots always move the whole way.
  double compensation = 1;
  bool fits = false;
};
inline constexpr int kCodedParity = 32;      // RS parity bytes per codeword: 16 errors or 32 erasures
inline constexpr int kCodedMaxData = 223;    // frame bytes per codeword
inline constexpr int kCodedCheckBytes = 8;   // the 64-bit keyed check
inline constexpr int kCodedLengthBits = 16;  // the header: the length
inline constexpr int kCodedStepBits = 6;     // and the step index
// The top of the step grid, over the mean centroid distance of level H: the 64 steps run from it down by
// 2^(1/8) each, so that the extractor needs no step (--hc-step only caps the embedder's choice).
inline constexpr double kCodedTopStep = 0.02;
inline constexpr int kCodedHeaderBits = kCodedLengthBits + kCodedStepBits;
inline constexpr int kCodedSeedCandidates = 16;  // longest base edges tried as seeds, both directions each
CodedLayout coded_layout(int coefficients, int payload_bytes);
// Copies of the header (its 22 bits through the K = 7 code) on n slots: about 1/32 of them, three at the least.
int coded_header_copies(int n);
// The longest payload (bytes) that fits N coefficients; 0 when none does.
int coded_capacity_bytes(int coefficients);

// The noise model (hc_model.cpp, docs/high_capacity.md): each coordinate plus independent noise of std sigma
// gives each WCV norm noise of std sqrt(3/2) sigma; the circular mean of C copies divides it by sqrt(C).
// Binary symbols sit step / 4 from their decision boundary, 2^m-ary ones step / 2^(m+1). With the inner code,
// the union bound of the K = 7 code's distance spectrum gives the bit error rate after Viterbi, a byte wrong
// with 8 times that; without it a symbol is wrong past its boundary (both sides) and a byte when any of its
// symbols is. A codeword fails beyond 16 wrong bytes. The probability that the header or any codeword fails:
double coded_failure_probability(const CodedLayout& l, double step, double sigma);
struct CodedSurvival {
  double sigma = 0;  // the largest per-coordinate noise std with failure probability <= 1e-3
  double noise_fraction =
      0;  // the uniform noise of that std, amplitude sqrt(3) sigma, / the mean centroid distance
  int quantize_bits =
      0;  // the coarsest bbox quantisation whose rounding (std step / sqrt 12) is within sigma
};
// `step` is the top step (absolute); `size` the mesh's mean centroid distance, `extent` its largest
// bounding-box side.
CodedSurvival coded_survival(const CodedLayout& l, double step, double size, double extent);
double coded_step_factor(int step_index);  // 2^(-index / 8)
// The largest step index (the smallest payload step) with which `l` survives 10% more than `bits`-bit
// quantisation over `extent` by the model at its compensation; -1 when even the largest step does not. Only
// indices from `min_index` (the cap --hc-step sets, coded_min_index) are taken.
int choose_step_index(const CodedLayout& l, double step, int bits, double extent, int min_index = 0);
// The embedder's choice: the step index and compensation (1, 0.95, .. 0.55) of least mean displacement,
// (compensation x step)^2, with which `l` survives `bits` bits as above (ties to the larger compensation); when
// none does, the cap's index at compensation 1. Sets both in `l` and says whether the target is met.
bool choose_step(CodedLayout& l, double step, int bits, double extent, int min_index = 0);
// The first index whose step is at most `step_fraction` (over the size): ceil(8 log2(top / fraction)).
int coded_min_index(double step_fraction);
// The rounding std of `bits`-bit quantisation over `extent`: extent / (2^bits - 1) / sqrt(12).
double quantization_sigma(int bits, double extent);
// The longest payload (bytes) for which choose_step_index finds a step; 0 when none does.
int coded_capacity_at(int coefficients, double step, int bits, double extent, int min_index = 0);

// The modulation step at `level`: step_fraction x the mean distance of its points to their centroid.
double coded_step(const Hierarchy& h, int level, double step_fraction);

struct CodedPlan {
  int level = 0, edges = 0;
  double size = 0, step = 0;  // mean centroid distance of level H's points; the top step (kCodedTopStep x size)
  int seed = -1;
  bool seed_reversed = false;
  std::vector<int> order;          // traversal position -> edge
  std::vector<Vec3> u;             // per edge, its direction (turned by the traversal)
  std::vector<int> slot_position;  // slot -> traversal position (keyed)
  std::vector<double> dither;      // per slot, a fraction of the step in [0, 1)
};
// seed_candidate: which of the longest base edges (level J) seeds the traversal, followed down its
// subdivision to level H; direction -1: its canonical direction, 0 / 1 as stored / reversed. `traversals` may
// be given to share work between hypotheses.
CodedPlan plan_coded(const Hierarchy& h, const Keys& keys, int level, int seed_candidate = 0, int direction = -1,
                     TraversalCache* traversals = nullptr);

// Throws ParameterError when the payload does not fit (naming the capacity).
std::unique_ptr<LevelMarker> make_coded_marker(CodedPlan plan, const std::vector<std::uint8_t>& payload,
                                               const Keys& keys, int step_index = 0, double compensation = 1);

struct CodedReading {
  Unframed payload;
  int hypotheses = 0;       // synchronisation hypotheses x the steps tried on each (each at most one check)
  int seed_candidate = -1;  // the one that verified
  int symbol_bits = 0, copies = 0, corrected_bytes = 0, erased_bytes = 0, step_index = 0;
  long long capacity_bits = 0;
};
CodedReading extract_coded(const Hierarchy& h, const Keys& keys, int level);

}  // namespace hwm
