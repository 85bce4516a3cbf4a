// M-symbol scalar Costa scheme (SCS, Eggers et al.; eqs. (1), (4), (6) of the paper): codewords
// u_k = k * step / M + dither for k >= 0, restricted to [lo, hi]; codeword k carries symbol k mod M.
// Shared by the robust (M = 2, on WCV norms) and fragile (M symbols, on angles and norm ratios) marks.
#pragma once

#include <cmath>
#include <limits>

namespace hwm {

struct ScalarCosta {
  double step = 1;  // Delta: distance between two codewords of the same symbol
  int symbols = 2;  // M
  double dither = 0;
  double lo = 0;
  double hi = std::numeric_limits<double>::infinity();

  double cell() const { return step / symbols; }
  double codeword(long long k) const { return static_cast<double>(k) * cell() + dither; }
  long long first_valid() const {
    const double q = std::ceil((lo - dither) / cell());
    long long k = q > 0 && q < 1e18 ? static_cast<long long>(q) : 0;  // NaN or negative: the first codeword
    while (codeword(k) < lo) ++k;
    return k;
  }
  long long last_valid() const {
    const double q = std::floor((hi - dither) / cell());
    if (!std::isfinite(hi) || !(q < 1e18)) return std::numeric_limits<long long>::max() / 4;
    long long k = q > 0 ? static_cast<long long>(q) : 0;
    while (k > 0 && codeword(k) > hi) --k;
    return k;
  }
  // Index of the nearest valid codeword (ties go to the larger index).
  // Clamped in floating point before the conversion, so that a NaN or huge x (a corrupted mesh; found by
  // fuzzing) reads as an end codeword instead of an undefined cast.
  long long nearest_index(double x) const {
    const double q = std::floor((x - dither) / cell() + 0.5);
    const long long a = first_valid(), b = last_valid();
    if (!(q > static_cast<double>(a))) return a;
    if (!(q < static_cast<double>(b))) return b;
    return static_cast<long long>(q);
  }
  int symbol_of(double x) const { return static_cast<int>(nearest_index(x) % symbols); }
  // Nearest valid codeword carrying symbol l (eq. (6)'s constrained codebook); NaN if none.
  double nearest_with_symbol(double x, int l) const {
    const double base = dither + l * cell();
    const long long a = first_valid(), b = last_valid();
    // Clamped before the conversion (a NaN or huge x must not be an undefined cast).
    const double zd = std::floor((x - base) / step + 0.5);
    const double zlo = static_cast<double>(a / symbols - 1), zhi = static_cast<double>(b / symbols + 1);
    const long long z = !(zd > zlo) ? a / symbols - 1 : !(zd < zhi) ? b / symbols + 1 : static_cast<long long>(zd);
    long long k = z * symbols + l;
    while (k < a) k += symbols;
    while (k > b) k -= symbols;
    if (k < a || k < 0) return std::numeric_limits<double>::quiet_NaN();
    // The clamped choice may not be the nearest when both neighbours are valid.
    double best = codeword(k);
    for (long long c : {k - symbols, k + symbols})
      if (c >= a && c <= b && std::abs(codeword(c) - x) < std::abs(best - x)) best = codeword(c);
    return best;
  }
  // Eq. (2): x moved `alpha` of the way to u, the nearest valid codeword carrying symbol l. Where the
  // codebook's ends leave u more than step / 2 from x (next to lo = 0: the zero norm of a flat part), the
  // move stops step / 2 short of u at most, as it does everywhere inside, so the result still reads as l
  // for alpha >= 1/2. NaN if no codeword carries l.
  double embed_towards(double x, int l, double alpha) const {
    const double u = nearest_with_symbol(x, l);
    const double half = step / 2;
    return std::abs(u - x) <= half ? x + alpha * (u - x) : u + (1 - alpha) * (x < u ? -half : half);
  }
  // Signed distance of x to the nearest decision boundary of its cell (positive inside).
  double margin(double x) const {
    const long long k = nearest_index(x);
    return 0.5 * cell() - std::abs(x - codeword(k));
  }
};

}  // namespace hwm
