// The fragile mark's steps (fragile.h): the options' checks, the paper's steps, the tolerance classes and the
// lattice steps, the storage specifications, and the steps an embedding takes for a mesh.

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <numeric>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include <optional>

#include "core/error.h"
#include "schemes/edge_order.h"
#include "schemes/scalar_costa.h"

#include "schemes/fragile_internal.h"

namespace hwm {

namespace fragile_detail {

void check_options(const FragileOptions& o) {
  if (o.symbols < 2 || o.symbols > 4096) throw ParameterError("M must be between 2 and 4096");
  if (!(o.alpha_theta > 0 && o.alpha_theta <= 1) || !(o.alpha_r > 0 && o.alpha_r <= 1))
    throw ParameterError("alpha_theta and alpha_r must be in (0, 1]");
  if (!(o.tolerance >= 0) || !std::isfinite(o.tolerance))
    throw ParameterError("the fragile tolerance must be 0 (from the storage) or a positive distance");
}

void check_steps(const FragileSteps& s, int M) {
  if (s.tolerant()) {
    if (!(s.lattice_step > 0) || !std::isfinite(s.lattice_step))
      throw ParameterError("the lattice step must be positive");
  } else {
    if (!(s.delta_theta > 0 && s.delta_theta <= 90 * M)) throw ParameterError("Delta_theta out of range");
    if (!(s.delta_r > 0) || !std::isfinite(s.delta_r)) throw ParameterError("Delta_r must be positive");
  }
  if (!(s.ratio_bin > 0) || !std::isfinite(s.ratio_bin))
    throw ParameterError("the gr value range must be positive");
  if (!(s.rho >= 0) || !std::isfinite(s.rho)) throw ParameterError("rho must be 0 or positive");
}

FragileSteps paper_steps(const FragileOptions& o) {
  FragileSteps s;
  s.delta_theta = o.delta_theta;
  s.delta_r = o.delta_r;
  s.ratio_bin = kPaperRatioBin;
  s.storage = o.paper ? "paper" : "exact";
  return s;
}

double class_rho(int k) {
  const int octave = k >= 0 ? k / kClassesPerOctave : -((-k + kClassesPerOctave - 1) / kClassesPerOctave);
  return std::ldexp(kEighthPowers[k - octave * kClassesPerOctave], octave);
}

// The smallest class whose rho is at least `rho` (clamped to the ladder).
int class_of(double rho) {
  if (!(rho > class_rho(kLowestClass))) return kLowestClass;
  int k = static_cast<int>(std::ceil(kClassesPerOctave * std::log2(rho)));
  k = std::clamp(k, kLowestClass, kHighestClass + 1);
  while (k > kLowestClass && class_rho(k - 1) >= rho) --k;
  while (class_rho(k) < rho) ++k;
  return k;
}

// The tolerant steps for Dis over the unit length.
FragileSteps lattice_steps(double rho) {
  if (!(rho > 0 && rho < 0.05))
    throw ParameterError("the fragile tolerance is " + std::to_string(rho) +
                         " of the median level-1 edge length; at most 0.05 can be kept (a smaller "
                         "--fragile-tolerance or --storage, or a coarser mesh)");
  FragileSteps s;
  s.rho = rho;
  s.lattice_step = kCellPerDis * rho;
  // gr ranges of a fixed width, so that a verifier re-deriving another tolerance still reads the same ranges;
  // at the default tolerance about 1 edge in 50 lies near a range boundary (read in both).
  s.ratio_bin = kTolerantRatioBin;
  return s;
}

// Valid edges under tolerant steps `s` with the cell `cell` (mesh units); `limit` skips edges more than that
// many cells of `limit_cell` from the origin (the coarse passes of the scale search use a fixed subset);
// `valid` receives the per-edge result.
int count_lattice(const Tables& t, const ResiduePattern& p, int M, const FragileSteps& s, double cell, double dis,
                  const std::vector<EdgeView>& edges, double limit, double limit_cell,
                  std::vector<std::uint8_t>* valid, bool strict) {
  // Each edge reads on its own; the count is a sum of integers (the same for any thread count).
  return tbb::parallel_reduce(tbb::blocked_range<size_t>(0, edges.size(), 2048), 0,
                              [&](const tbb::blocked_range<size_t>& range, int count) {
  for (size_t e = range.begin(); e < range.end(); ++e) {
    const EdgeView& ev = edges[e];
    bool ok = false;
    if (ev.usable) {
      if ((std::abs(ev.v[0]) + std::abs(ev.v[1]) + std::abs(ev.v[2])) / limit_cell > limit) continue;
      const std::array<double, 3> c = {ev.v[0] / cell, ev.v[1] / cell, ev.v[2] / cell};
      // gr's own range first, then every range its slack reaches (at most 16 on either side).
      const long long range = ratio_range(ev.gr, s.ratio_bin);
      const double slack = ratio_slack(ev.gr, ev.length > 0 ? dis / ev.length : INFINITY);
      const long long lo = std::max(range - 16, ratio_range(ev.gr - slack, s.ratio_bin));
      const long long hi = std::min(range + 16, ratio_range(ev.gr + slack, s.ratio_bin));
      const std::array<double, 3> flipped = {-c[0], -c[1], c[2]};
      const bool near_tie = !strict && ev.tie <= kSafety * dis * ev.tie_slack;
      auto reads = [&](long long r) {
        return read_lattice(t, p, M, c, r, cell * ev.turn).valid ||
               (near_tie && read_lattice(t, p, M, flipped, r, cell * ev.turn).valid);
      };
      ok = reads(range);
      for (long long r = lo; r <= hi && !ok && !strict; ++r)
        if (r != range) ok = reads(r);
    }
    if (valid) (*valid)[e] = ok;
    count += ok;
  }
  return count;
  }, std::plus<int>());
}

// fragile_steps for level-1 sizes already measured.
FragileSteps resolve_steps(const LevelOneScale& sc, const FragileOptions& o, int precision) {
  if (o.steps) {
    check_steps(*o.steps, o.symbols);
    return *o.steps;
  }
  if (o.paper) return paper_steps(o);
  double coord = o.tolerance > 0 ? o.tolerance / std::sqrt(3.0)
                                 : storage_coordinate_error(o.storage, sc.max_abs, sc.rms);
  if (precision > 0 && sc.max_abs > 0)  // the output's own rounding comes on top
    coord += 0.5 * std::pow(10.0, std::floor(std::log10(sc.max_abs)) + 1 - precision);
  const double dis = coord * std::sqrt(3.0);
  if (!(dis > 0)) return paper_steps(o);
  if (!(sc.unit > 0)) throw NotSemiregularError("level-1 faces of zero size: no tolerance can be derived");
  const double needed = dis / sc.unit;
  const int k = class_of(needed);
  // A tolerance beyond the ladder keeps its own value, for lattice_steps to refuse in its words.
  FragileSteps s = lattice_steps(k <= kHighestClass ? class_rho(k) : needed);
  s.tolerance = s.rho * sc.unit;
  s.tolerance_class = k <= kHighestClass ? k : 0;
  s.coordinate_error = coord;
  s.storage = o.tolerance > 0 ? "tolerance" : storage_name(o.storage);
  check_steps(s, o.symbols);
  return s;
}

}  // namespace fragile_detail

using namespace fragile_detail;

StorageSpec parse_storage(const std::string& text, const std::string& where) {
  StorageSpec s;
  auto number = [&](const std::string& v, int lo, int hi) {
    int n = -1;
    const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || p != v.data() + v.size() || n < lo || n > hi)
      throw ParameterError(where + ": '" + text + "' needs a whole number from " + std::to_string(lo) +
                           " to " + std::to_string(hi));
    return n;
  };
  if (text == "default")
    s.kind = StorageSpec::Kind::kDefault;
  else if (text == "exact")
    s.kind = StorageSpec::Kind::kExact;
  else if (text == "float32")
    s.kind = StorageSpec::Kind::kFloat32;
  else if (text.rfind("digits:", 0) == 0) {
    s.kind = StorageSpec::Kind::kDigits;
    s.n = number(text.substr(7), 1, 17);
  } else if (text.rfind("decimals:", 0) == 0) {
    s.kind = StorageSpec::Kind::kDecimals;
    s.n = number(text.substr(9), 0, 17);
  } else
    throw ParameterError(where + ": storage takes default, exact, float32, digits:N or decimals:N, not '" +
                         text + "'");
  return s;
}

std::string storage_name(const StorageSpec& s) {
  switch (s.kind) {
    case StorageSpec::Kind::kDefault:
      return "default";
    case StorageSpec::Kind::kExact:
      return "exact";
    case StorageSpec::Kind::kFloat32:
      return "float32";
    case StorageSpec::Kind::kDigits:
      return "digits:" + std::to_string(s.n);
    case StorageSpec::Kind::kDecimals:
      return "decimals:" + std::to_string(s.n);
  }
  return "default";
}

double storage_coordinate_error(const StorageSpec& s, double max_abs_coordinate, double rms_size) {
  const double x = max_abs_coordinate + 2 * rms_size;  // after a translation by up to 2 S
  switch (s.kind) {
    case StorageSpec::Kind::kExact:
      return 0;
    case StorageSpec::Kind::kFloat32:
      return x * 0x1.0p-24;
    case StorageSpec::Kind::kDigits:
      return x * 0.5 * std::pow(10.0, 1 - s.n);
    case StorageSpec::Kind::kDecimals:
      return 0.5 * std::pow(10.0, -s.n);
    case StorageSpec::Kind::kDefault:
      return kDefaultStorage * rms_size;
  }
  return 0;
}

// Non-negative finite doubles order as their bit patterns do, so a histogram of the top 16 bits finds the
// bucket that holds rank n / 2 and only the bucket is selected from (a fifth of nth_element's time at 49k
// lengths); a negative zero, a negative or a non-finite value, or a short list, goes to nth_element.
double median_length(const std::vector<double>& v) {
  if (v.empty()) return 0;
  const size_t k = v.size() / 2;
  const auto select = [](std::vector<double> w, size_t rank) {
    std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(rank), w.end());
    return w[rank];
  };
  if (v.size() < 4096) return select(v, k);
  std::vector<std::uint32_t> count(size_t{1} << 16, 0);
  for (double x : v) {
    if (std::signbit(x) || !std::isfinite(x)) return select(v, k);
    ++count[std::bit_cast<std::uint64_t>(x) >> 48];
  }
  size_t below = 0, bucket = 0;
  while (below + count[bucket] <= k) below += count[bucket++];
  std::vector<double> in;
  in.reserve(count[bucket]);
  for (double x : v)
    if (std::bit_cast<std::uint64_t>(x) >> 48 == bucket) in.push_back(x);
  return select(std::move(in), k - below);
}

FragileSteps fragile_steps(const Hierarchy& h, const FragileOptions& o, int precision, LevelOneFaceLists* stars) {
  if (h.num_levels() < 1) throw NotSemiregularError("the fragile mark needs at least one subdivision level");
  check_options(o);
  if (o.steps || o.paper) return resolve_steps(LevelOneScale{}, o, precision);
  LevelOneFaceLists built = level_one_stars(h);
  const FragileSteps s = resolve_steps(level_one_scale(h, local_lengths(h, nullptr, &built)), o, precision);
  if (stars) *stars = std::move(built);
  return s;
}


}  // namespace hwm
