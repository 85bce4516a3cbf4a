#include "schemes/hc_coded.h"

extern "C" {
#include <fec.h>
}

#include <algorithm>
#include <cmath>
#include <numbers>
#include <complex>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "core/error.h"
#include "core/mesh_stats.h"
#include "schemes/edge_order.h"
#include "schemes/robust_coding.h"

namespace hwm {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr std::uint64_t kPermutationStream = 11, kDitherStream = 12;

// The header: the 16-bit length and the 6-bit step index through the K = 7 code (56 coded bits), at the step it
// names, repeated on coded_header_copies slots (about 1/32 of them, three copies at the least).
constexpr int kHeaderBits = kCodedHeaderBits;
constexpr int kHeaderCoded = 2 * (kHeaderBits + 6);
int header_copies(int n) { return coded_header_copies(n); }
Bits header_bits(int length, int step_index) {
  const int v = (length << kCodedStepBits) | step_index;
  Bits b(kHeaderBits);
  for (int i = 0; i < kHeaderBits; ++i) b[i] = static_cast<std::uint8_t>((v >> (kHeaderBits - 1 - i)) & 1);
  return b;
}

constexpr int kConvTail = 6;

// Stream position -> byte of the codewords laid end to end: byte j of every codeword, then byte j + 1.
std::vector<int> interleaving(const std::vector<int>& data_bytes) {
  std::vector<int> start, len;
  int at = 0, longest = 0;
  for (int d : data_bytes) start.push_back(at), len.push_back(d + kCodedParity), at += d + kCodedParity;
  for (int l : len) longest = std::max(longest, l);
  std::vector<int> order;
  order.reserve(static_cast<size_t>(at));
  for (int j = 0; j < longest; ++j)
    for (size_t i = 0; i < len.size(); ++i)
      if (j < len[i]) order.push_back(start[i] + j);
  return order;
}

struct Rs {
  explicit Rs(int data) : rs(init_rs_char(8, 0x11d, 1, 1, kCodedParity, 255 - kCodedParity - data)) {
    if (!rs) throw Error("high-capacity code: libfec could not set up the Reed-Solomon code");
  }
  ~Rs() { free_rs_char(rs); }
  Rs(const Rs&) = delete;
  Rs& operator=(const Rs&) = delete;
  void* rs;
};

// The checked frame: the 64-bit keyed BLAKE2b of "hwm hc coded", the length and the payload.
std::uint64_t frame_check(const std::vector<std::uint8_t>& payload, const Keys& keys) {
  static const char kDomain[] = "hwm hc coded";
  std::vector<std::uint8_t> m(kDomain, kDomain + sizeof kDomain - 1);
  m.push_back(static_cast<std::uint8_t>(payload.size() >> 8));
  m.push_back(static_cast<std::uint8_t>(payload.size() & 0xff));
  m.insert(m.end(), payload.begin(), payload.end());
  return keyed_checksum64(m, keys.get(KeyId::kHc));
}

int gray(int v) { return v ^ (v >> 1); }
int ungray(int g) {
  int v = 0;
  for (; g; g >>= 1) v ^= g;
  return v;
}

// The unit direction of the edges of level j, each turned to run from the endpoint the traversal `order`
// meets first to the other: connectivity alone decides, so a renumbering or noise cannot turn it round. The
// seed's endpoints are met together: it runs as the hypothesis walks it; other components' first edges, by
// coordinates.
std::vector<Vec3> edge_directions(const Hierarchy& h, int j, const std::vector<int>& order, int seed,
                                  bool reversed) {
  const Level& l = h.levels[j];
  const DetailLevel& d = h.details[j];
  std::vector<long long> rank(l.points.size(), -1);
  for (size_t i = 0; i < order.size(); ++i) {
    int a = d.edges[order[i]][0], b = d.edges[order[i]][1];
    if (rank[a] < 0 && rank[b] < 0) {
      const Vec3 pa = l.points[a], pb = l.points[b];
      const bool swap = order[i] == seed ? reversed : std::tie(pb.x, pb.y, pb.z) < std::tie(pa.x, pa.y, pa.z);
      if (swap) std::swap(a, b);
    }
    for (int v : {a, b})
      if (rank[v] < 0) rank[v] = 2 * static_cast<long long>(i) + (v == b);
  }
  std::vector<Vec3> u(d.edges.size());
  for (size_t e = 0; e < d.edges.size(); ++e) {
    int a = d.edges[e][0], b = d.edges[e][1];
    if (rank[b] < rank[a]) std::swap(a, b);
    const Vec3 v = l.points[b] - l.points[a];
    const double len = norm(v);
    u[e] = len > 0 ? v / len : Vec3{1, 0, 0};
  }
  return u;
}

// Slot k's value and alphabet size under layout `l` for the coded bytes `coded`.
struct SlotTargets {
  std::vector<int> value, alphabet;
  int header_slots = 0;
  double payload_factor = 1;  // the step of every slot over the largest
  double compensation = 1;    // of the payload's slots (the header's move the whole way)
};
SlotTargets slot_targets(const CodedLayout& l, const std::vector<std::uint8_t>& stream) {
  SlotTargets t;
  t.value.resize(l.coefficients);
  t.alphabet.resize(l.coefficients);
  t.header_slots = l.header_slots;
  t.payload_factor = coded_step_factor(l.step_index);
  t.compensation = l.compensation;
  const Bits header = convolve_k7(header_bits(l.payload_bytes, l.step_index));
  for (int k = 0; k < l.header_slots; ++k) {
    t.value[k] = header[k % kHeaderCoded];
    t.alphabet[k] = 2;
  }
  const int m = l.symbol_bits;
  std::vector<int> symbol(l.symbols, 0);
  if (l.convolutional) {
    const Bits coded = convolve_k7(bits_from_bytes(stream));
    for (int s = 0; s < l.symbols; ++s) symbol[s] = coded[s];
  } else {
    for (int s = 0; s < l.symbols; ++s) {
      int v = 0;
      for (int b = 0; b < m; ++b) {
        const long long bit = static_cast<long long>(s) * m + b;
        const int x = bit < 8LL * l.coded_bytes ? (stream[bit / 8] >> (7 - bit % 8)) & 1 : 0;
        v = (v << 1) | x;
      }
      symbol[s] = gray(v);
    }
  }
  for (int k = l.header_slots; k < l.coefficients; ++k) {
    t.value[k] = symbol[(k - l.header_slots) % l.symbols];
    t.alphabet[k] = 1 << m;
  }
  return t;
}

// The residue target of value v of an alphabet of a, in units of the step.
double target_fraction(double dither, int v, int a) {
  const double f = dither + static_cast<double>(v) / a;
  return f - std::floor(f);
}

class CodedMarker : public LevelMarker {
 public:
  CodedMarker(CodedPlan plan, SlotTargets targets)
      : plan_(std::move(plan)),
        t_(std::move(targets)),
        slot_(static_cast<size_t>(plan_.edges), -1),
        offset_(static_cast<size_t>(plan_.edges), 0.0) {
    for (int k = 0; k < plan_.edges; ++k) slot_[plan_.order[plan_.slot_position[k]]] = k;
  }
  int level() const override { return plan_.level; }
  bool marked(int) const override { return true; }
  void embed(Hierarchy& h) override {
    for (int e = 0; e < plan_.edges; ++e) {
      const Vec3 c = h.details[level()].wcv[e];
      const int k = slot_[e];
      const double x = dot(c, plan_.u[e]), step = step_of(k);
      const double tau = target_fraction(plan_.dither[k], t_.value[k], t_.alphabet[k]) * step;
      const double move = tau + step * std::round((x - tau) / step) - x;
      const double alpha = k < t_.header_slots ? 1.0 : t_.compensation;
      if (alpha != 1) offset_[e] = (alpha - 1) * move / step;
      set(h, e, c + plan_.u[e] * (alpha * move));
    }
    anchor_finer_levels(h);
  }
  // The finer levels' WCVs turned so that only the moved odd points move: a point of level H - 1 slid by d
  // would drag the finer points of its edges by d / 2 (their predictions are midpoints), and with them the
  // details they carry; each finer WCV takes the shift of its prediction off.
  void anchor_finer_levels(Hierarchy& h) const {
    const int H = level();
    std::vector<Vec3> shift(h.levels[H - 1].points.size());
    for (const auto& [e, d] : deltas_) shift[h.details[H].odd[e]] += d;
    for (int j = H - 1; j >= 1; --j) {
      const DetailLevel& d = h.details[j];
      std::vector<Vec3> next(h.levels[j - 1].points.size());
      for (size_t v = 0; v < d.even.size(); ++v) next[d.even[v]] = shift[v];
      for (size_t e = 0; e < d.edges.size(); ++e) {
        const Vec3 s = (shift[d.edges[e][0]] + shift[d.edges[e][1]]) * 0.5;
        if (s.x != 0 || s.y != 0 || s.z != 0) h.set_wcv(j, static_cast<int>(e), d.wcv[e] - s);
      }
      shift = std::move(next);
    }
  }
  bool keeps(const Hierarchy& h, int e, const Vec3& pt) const override {
    const int k = slot_[e];
    const double u = dot(wcv_for(h, level(), e, pt), plan_.u[e]) / step_of(k) -
                     target_fraction(plan_.dither[k], t_.value[k], t_.alphabet[k]) - offset_[e];
    return std::abs(u - std::round(u)) < 1.0 / (8 * t_.alphabet[k]);
  }

 private:
  double step_of(int) const { return plan_.step * t_.payload_factor; }
  CodedPlan plan_;
  SlotTargets t_;
  std::vector<int> slot_;       // edge -> slot
  std::vector<double> offset_;  // edge -> where embed() left it from its lattice point, in steps (compensation)
};

struct Symbol {
  int value = 0;
  double reliability = 0;  // in [0, 1]
};
// The circular mean of the phases of `slots` read at alphabet a.
Symbol read_symbol(const std::vector<std::complex<double>>& phasor, int first, int stride, int end, int a) {
  std::complex<double> z = 0;
  int n = 0;
  for (int k = first; k < end; k += stride, ++n) z += phasor[k];
  Symbol s;
  if (n == 0 || std::abs(z) == 0) return s;
  double x = std::arg(z) / kTwoPi * a;
  if (x < 0) x += a;
  const double r = std::round(x);
  s.value = static_cast<int>(r) % a;
  s.reliability = 2 * (0.5 - std::abs(x - r)) * std::abs(z) / n;
  return s;
}

// The soft value of binary symbol `first` (positive for 1): minus the real part of its copies' phasor sum.
double soft_bit(const std::vector<std::complex<double>>& phasor, int first, int stride, int end) {
  double x = 0;
  for (int k = first; k < end; k += stride) x -= phasor[k].real();
  return x;
}

}  // namespace

CodedLayout coded_layout(int coefficients, int payload_bytes) {
  CodedLayout l;
  l.coefficients = coefficients;
  l.payload_bytes = payload_bytes;
  l.header_slots = kHeaderCoded * header_copies(coefficients);
  if (payload_bytes < 0 || payload_bytes >= (1 << kCodedLengthBits)) return l;
  const int frame = payload_bytes + kCodedCheckBytes;
  const int codewords = (frame + kCodedMaxData - 1) / kCodedMaxData;
  for (int i = 0; i < codewords; ++i)
    l.data_bytes.push_back(frame / codewords + (i < frame % codewords ? 1 : 0));
  l.coded_bytes = frame + kCodedParity * codewords;
  const int slots = coefficients - l.header_slots;
  if (slots <= 0) return l;
  const long long conv_symbols = 2 * (8LL * l.coded_bytes + kConvTail);
  if (conv_symbols <= slots) {
    l.convolutional = true;
    l.symbol_bits = 1;
    l.symbols = static_cast<int>(conv_symbols);
  }
  for (int m = 1; m <= 4 && !l.convolutional && l.symbols == 0; ++m) {
    const long long symbols = (8LL * l.coded_bytes + m - 1) / m;
    if (symbols <= slots) l.symbol_bits = m, l.symbols = static_cast<int>(symbols);
  }
  if (l.symbols == 0) return l;
  l.min_copies = slots / l.symbols;
  l.fits = true;
  return l;
}

int coded_capacity_bytes(int coefficients) {
  int lo = 0, hi = (1 << kCodedLengthBits) - 1;
  if (!coded_layout(coefficients, 0).fits) return 0;
  while (lo < hi) {
    const int mid = lo + (hi - lo + 1) / 2;
    if (coded_layout(coefficients, mid).fits)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

double coded_step(const Hierarchy& h, int level, double step_fraction) {
  return step_fraction * mean_distance_to_center(h.levels[level].points);
}

namespace {

// The seeds of the traversal at level H come from the base mesh (level J), whose edges differ in length far
// more than level H's do, so that noise does not reorder the longest (the robust mark's seeds): the c-th
// longest base edge, walked from one endpoint, is followed down its subdivision (the half that starts at that
// endpoint, level by level) to a half-edge of level H.
class SeedDescent {
 public:
  SeedDescent(const Hierarchy& h, int level) : h_(h), level_(level), base_(h.num_levels()) {
    lengths_ = edges_by_length(h, base_);
    for (int j = base_ - 1; j >= level; --j) {
      auto& m = index_[j];
      const auto& edges = h.details[j].edges;
      m.reserve(edges.size());
      for (size_t e = 0; e < edges.size(); ++e) m.emplace(key(edges[e][0], edges[e][1]), static_cast<int>(e));
    }
  }
  int candidates() const { return static_cast<int>(lengths_.size()); }
  int base_edge(int c) const { return lengths_[c]; }
  bool canonical(int c) const { return canonical_seed_reversed(h_, base_, lengths_[c]); }
  // The level-H edge and whether it runs from its second endpoint to its first.
  std::pair<int, bool> seed(int c, bool reversed) const {
    int e = lengths_[c];
    for (int j = base_; j > level_; --j) {
      const DetailLevel& d = h_.details[j];
      const int from = d.even[d.edges[e][reversed ? 1 : 0]], odd = d.odd[e];
      const auto it = index_.at(j - 1).find(key(from, odd));
      if (it == index_.at(j - 1).end())
        throw Error("high-capacity seed: the subdivision of a base edge is not in level " +
                    std::to_string(j - 1));
      e = it->second;
      reversed = h_.details[j - 1].edges[e][0] != from;
    }
    return {e, reversed};
  }

 private:
  static std::uint64_t key(int a, int b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
  }
  const Hierarchy& h_;
  int level_, base_;
  std::vector<int> lengths_;
  std::map<int, std::unordered_map<std::uint64_t, int>> index_;
};

// What depends on the key and the edge count alone: the slot permutation and the dithers.
void keyed_slots(const Keys& keys, int edges, std::vector<int>& slot_position, std::vector<double>& dither) {
  slot_position = keyed_permutation(keys.get(KeyId::kHc), edges, kPermutationStream);
  KeyedStream s(keys.get(KeyId::kHc), kDitherStream);
  dither.resize(static_cast<size_t>(edges));
  for (double& t : dither) t = s.next_double();
}

// The top step of level H; throws ParameterError where the level has no edges or no extent.
double top_step(const Hierarchy& h, int level) {
  if (h.details[level].edges.empty()) throw ParameterError("high-capacity level " + std::to_string(level) + " has no edges");
  const double step = coded_step(h, level, kCodedTopStep);
  if (!(step > 0) || !std::isfinite(step))
    throw ParameterError("high-capacity level " + std::to_string(level) + " has no extent to set a step on");
  return step;
}

}  // namespace

CodedPlan plan_coded(const Hierarchy& h, const Keys& keys, int level, int seed_candidate, int direction,
                     TraversalCache* traversals) {
  CodedPlan p;
  p.level = level;
  p.edges = static_cast<int>(h.details[level].edges.size());
  p.step = top_step(h, level);
  p.size = p.step / kCodedTopStep;
  const SeedDescent seeds(h, level);
  if (seed_candidate < 0 || seed_candidate >= seeds.candidates())
    throw ParameterError("no such high-capacity seed candidate");
  const bool reversed = direction < 0 ? seeds.canonical(seed_candidate) : direction == 1;
  std::tie(p.seed, p.seed_reversed) = seeds.seed(seed_candidate, reversed);
  p.order = traversals ? traversals->get(h, level, p.seed, p.seed_reversed)
                       : edges_by_traversal(h, level, p.seed, p.seed_reversed);
  p.u = edge_directions(h, level, p.order, p.seed, p.seed_reversed);
  keyed_slots(keys, p.edges, p.slot_position, p.dither);
  return p;
}

std::unique_ptr<LevelMarker> make_coded_marker(CodedPlan plan, const std::vector<std::uint8_t>& payload,
                                               const Keys& keys, int step_index, double compensation) {
  CodedLayout l = coded_layout(plan.edges, static_cast<int>(payload.size()));
  l.step_index = step_index;
  l.compensation = compensation;
  if (!l.fits)
    throw ParameterError(
        "high-capacity payload does not fit: " + std::to_string(payload.size()) + " bytes, but the " +
        std::to_string(plan.edges) + " edges of level " + std::to_string(plan.level) + " hold " +
        std::to_string(coded_capacity_bytes(plan.edges)) +
        " bytes with the code (docs/high_capacity.md; --hc-scheme paper holds more, unprotected)");
  std::vector<std::uint8_t> frame = payload;
  const std::uint64_t check = frame_check(payload, keys);
  for (int i = 7; i >= 0; --i) frame.push_back(static_cast<std::uint8_t>(check >> (8 * i)));
  std::vector<std::uint8_t> codewords;
  size_t at = 0;
  for (int d : l.data_bytes) {
    Rs rs(d);
    std::vector<std::uint8_t> block(frame.begin() + static_cast<long>(at),
                                    frame.begin() + static_cast<long>(at + d));
    std::vector<std::uint8_t> parity(kCodedParity);
    encode_rs_char(rs.rs, block.data(), parity.data());
    codewords.insert(codewords.end(), block.begin(), block.end());
    codewords.insert(codewords.end(), parity.begin(), parity.end());
    at += static_cast<size_t>(d);
  }
  const std::vector<int> order = interleaving(l.data_bytes);
  std::vector<std::uint8_t> stream(order.size());
  for (size_t p = 0; p < order.size(); ++p) stream[p] = codewords[static_cast<size_t>(order[p])];
  return std::make_unique<CodedMarker>(std::move(plan), slot_targets(l, stream));
}

namespace {

// The coded bytes of layout `l` from the slots' phasors (the header's `hs` slots first), in stream order:
// through the Viterbi decoder, or symbol by symbol with each byte's reliability (the least of its symbols').
std::vector<std::uint8_t> read_stream(const CodedLayout& l, const std::vector<std::complex<double>>& phasor,
                                      int hs, std::vector<double>& reliability) {
  const int n = static_cast<int>(phasor.size()), m = l.symbol_bits;
  std::vector<std::uint8_t> stream(static_cast<size_t>(l.coded_bytes), 0);
  reliability.assign(static_cast<size_t>(l.coded_bytes), 1.0);
  if (l.convolutional) {
    std::vector<double> soft(static_cast<size_t>(l.symbols));
    for (int b = 0; b < l.symbols; ++b) soft[b] = soft_bit(phasor, hs + b, l.symbols, n);
    return bytes_from_bits(viterbi_k7(soft, 8 * l.coded_bytes));
  }
  for (int s = 0; s < l.symbols; ++s) {
    const Symbol sym = read_symbol(phasor, hs + s, l.symbols, n, 1 << m);
    const int v = ungray(sym.value);
    for (int b = 0; b < m; ++b) {
      const long long bit = static_cast<long long>(s) * m + b;
      if (bit >= 8LL * l.coded_bytes) break;
      if ((v >> (m - 1 - b)) & 1) stream[bit / 8] |= static_cast<std::uint8_t>(1 << (7 - bit % 8));
      reliability[bit / 8] = std::min(reliability[bit / 8], sym.reliability);
    }
  }
  return stream;
}

struct CodewordsRead {
  std::vector<std::uint8_t> frame;  // the data bytes of every codeword, corrected where the code could
  int corrected = 0, erased = 0;
};
// The stream de-interleaved and each codeword decoded: with the least reliable bytes (below 0.2, at most 16)
// erased where there are reliabilities, else, or when that fails, errors only; beyond the code, as read (the
// keyed check then refuses the frame).
CodewordsRead decode_codewords(const CodedLayout& l, const std::vector<std::uint8_t>& stream,
                               const std::vector<double>& reliability) {
  const std::vector<int> order = interleaving(l.data_bytes);
  std::vector<std::uint8_t> coded(stream.size());
  std::vector<double> rel(stream.size());
  for (size_t p = 0; p < order.size(); ++p) coded[order[p]] = stream[p], rel[order[p]] = reliability[p];
  CodewordsRead out;
  size_t at = 0;
  for (int dbytes : l.data_bytes) {
    const int len = dbytes + kCodedParity;
    const std::vector<std::uint8_t> block(coded.begin() + static_cast<long>(at),
                                          coded.begin() + static_cast<long>(at + len));
    std::vector<int> weak;
    for (int i = 0; i < len; ++i)
      if (!l.convolutional && rel[at + i] < 0.2) weak.push_back(i);
    std::stable_sort(weak.begin(), weak.end(), [&](int i, int j) { return rel[at + i] < rel[at + j]; });
    if (static_cast<int>(weak.size()) > kCodedParity / 2) weak.resize(kCodedParity / 2);
    Rs rs(dbytes);
    std::vector<std::uint8_t> trial = block;
    int r =
        weak.empty() ? -1 : decode_rs_char(rs.rs, trial.data(), weak.data(), static_cast<int>(weak.size()));
    if (r >= 0) out.erased += static_cast<int>(weak.size());
    if (r < 0) {
      trial = block;
      r = decode_rs_char(rs.rs, trial.data(), nullptr, 0);
    }
    if (r < 0)
      trial = block;
    else
      out.corrected += r;
    out.frame.insert(out.frame.end(), trial.begin(), trial.begin() + dbytes);
    at += static_cast<size_t>(len);
  }
  return out;
}

}  // namespace

CodedReading extract_coded(const Hierarchy& h, const Keys& keys, int level) {
  CodedReading x;
  const int n = static_cast<int>(h.details[level].edges.size());
  x.capacity_bits = 8LL * coded_capacity_bytes(n);
  if (!coded_layout(n, 0).fits) {
    x.payload.problem =
        "level " + std::to_string(level) + " has " + std::to_string(n) + " edges, too few for the code";
    return x;
  }
  TraversalCache traversals;
  const double top = top_step(h, level);
  std::vector<int> slot_position;
  std::vector<double> dither;
  keyed_slots(keys, n, slot_position, dither);
  const SeedDescent seeds(h, level);
  const DetailLevel& d = h.details[level];
  std::vector<std::complex<double>> phasor(n);
  std::string last_problem = "no header names the step it was read at";
  const int candidates = std::min(kCodedSeedCandidates, seeds.candidates());
  for (int c = 0; c < candidates; ++c) {
    const bool canonical = seeds.canonical(c);
    for (int flip = 0; flip < 2; ++flip) {
      const auto [seed, reversed] = seeds.seed(c, flip ? !canonical : canonical);
      const std::vector<int>& order = traversals.get(h, level, seed, reversed);
      const std::vector<Vec3> dir = edge_directions(h, level, order, seed, reversed);
      // Slots [from, to)'s residues at `step` as unit phasors.
      const auto read_slots = [&](int from, int to, double step) {
        for (int k = from; k < to; ++k) {
          const int e = order[slot_position[k]];
          const double u = dot(d.wcv[e], dir[e]) / step - dither[k];
          phasor[k] = std::polar(1.0, kTwoPi * (u - std::floor(u)));
        }
      };
      const int hs = kHeaderCoded * header_copies(n);
      // Every slot is at the payload's step, which the header names: each step is tried on the header, and
      // only a header that names the step it was read at, with a length that fits, goes on to the payload.
      for (int step_index = 0; step_index < (1 << kCodedStepBits); ++step_index) {
        ++x.hypotheses;
        const double step = top * coded_step_factor(step_index);
        read_slots(0, hs, step);
        std::vector<double> hsoft(kHeaderCoded);
        for (int b = 0; b < kHeaderCoded; ++b) hsoft[b] = soft_bit(phasor, b, kHeaderCoded, hs);
        int header = 0;
        for (std::uint8_t b : viterbi_k7(hsoft, kHeaderBits)) header = (header << 1) | b;
        const int length = header >> kCodedStepBits;
        if ((header & ((1 << kCodedStepBits) - 1)) != step_index) continue;
        CodedLayout l = coded_layout(n, length);
        l.step_index = step_index;
        if (!l.fits) {
          last_problem =
              "the length header reads " + std::to_string(length) + " bytes, more than the level holds";
          continue;
        }
        read_slots(hs, n, step);
        std::vector<double> reliability;
        const std::vector<std::uint8_t> stream = read_stream(l, phasor, hs, reliability);
        const CodewordsRead cw = decode_codewords(l, stream, reliability);
        const std::vector<std::uint8_t>& frame = cw.frame;
        std::vector<std::uint8_t> payload(frame.begin(), frame.begin() + length);
        std::uint64_t stored = 0;
        for (int i = 0; i < kCodedCheckBytes; ++i)
          stored = (stored << 8) | frame[static_cast<size_t>(length + i)];
        if (stored != frame_check(payload, keys)) {
          last_problem = "no synchronisation hypothesis gave a frame whose keyed check matches";
          continue;
        }
        x.payload.intact = true;
        x.payload.bytes = std::move(payload);
        x.seed_candidate = c;
        x.symbol_bits = l.symbol_bits;
        x.step_index = step_index;
        x.copies = l.min_copies;
        x.corrected_bytes = cw.corrected;
        x.erased_bytes = cw.erased;
        return x;
      }
    }
  }
  x.payload.problem = last_problem + " (" + std::to_string(x.hypotheses) + " hypotheses)";
  return x;
}

}  // namespace hwm
