// The noise model of the coded high-capacity mark (hc_coded.h, docs/high_capacity.md): the failure
// probability of a layout at a noise, what it survives, the step that meets a robustness target, the capacity
// at one.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "schemes/hc_coded.h"

namespace hwm {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kFailureTarget = 1e-3;
constexpr double kDesignMargin = 1.1;  // the noise a robustness target is designed for, over its own

double q_function(double x) { return 0.5 * std::erfc(x / std::sqrt(2.0)); }

// P(Binomial(n, p) > t).
double binomial_tail(int n, double p, int t) {
  if (p <= 0) return 0;
  if (p >= 1) return t < n ? 1 : 0;
  double sum = 0;
  const double lp = std::log(p), lq = std::log1p(-p);
  for (int k = t + 1; k <= n; ++k)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * lp +
                    (n - k) * lq);
  return std::min(1.0, sum);
}

// Symbols a byte's 8 bits touch at most (m = 3 straddles byte boundaries).
int symbols_per_byte(int m) { return 8 / m + (8 % m != 0 ? 1 : 0); }

// The K = 7, rate 1/2 code's bit-error weights B_d at distances 10, 12, .. 18 (its union bound).
constexpr int kConvDistance[] = {10, 12, 14, 16, 18};
constexpr double kConvWeight[] = {36, 211, 1404, 11633, 77433};

// The union bound of the K = 7 code's bit error rate after Viterbi for binary symbols whose soft values have
// a Gaussian-equivalent signal-to-noise ratio x.
double conv_bit_error(double x) {
  double bit = 0;
  for (int i = 0; i < 5; ++i) bit += kConvWeight[i] * q_function(std::sqrt(kConvDistance[i]) * x);
  return std::min(0.5, bit);
}

double sinc(double x) { return x == 0 ? 1 : std::sin(kTwoPi / 2 * x) / (kTwoPi / 2 * x); }

// The sum of C copies' cos(phase) of a binary symbol, the phase's noise std s (radians) plus the embedder's
// self-noise, uniform over +-pi b (b = 1 - compensation): mean C sinc(b) e^(-s^2/2), variance
// C ((1 + sinc(2 b) e^(-2 s^2)) / 2 - mean^2 / C^2); where the noise is small the residues' own Gaussian tail
// (a margin of pi / 2 in phase) is the tighter, and the smaller of the two is taken.
double binary_snr(double s, double b, int copies) {
  if (s <= 0) return INFINITY;
  const double mean = sinc(b) * std::exp(-s * s / 2);
  const double var = std::max(1e-300, (1 + sinc(2 * b) * std::exp(-2 * s * s)) / 2 - mean * mean);
  return std::sqrt(static_cast<double>(copies)) * std::min(mean / std::sqrt(var), kTwoPi / 4 / s);
}

// A 2^m-ary symbol read as the angle of its copies' phasor sum: angle std
// sqrt((1 - sinc(2 b) e^(-2 s^2)) / (2 C)) / (sinc(b) e^(-s^2 / 2)), wrong past pi / 2^m on either side.
double symbol_error(double s, double b, int copies, int m) {
  if (s <= 0) return 0;
  const double spread = std::sqrt((1 - sinc(2 * b) * std::exp(-2 * s * s)) / (2.0 * copies)) /
                        (sinc(b) * std::exp(-s * s / 2));
  return std::min(1.0, 2 * q_function(kTwoPi / 2 / (1 << m) / spread));
}

}  // namespace

int coded_header_copies(int n) { return std::max(3, n / 32 / (2 * (kCodedHeaderBits + 6))); }

double coded_failure_probability(const CodedLayout& l, double step, double sigma) {
  if (!l.fits) return 1;
  if (sigma <= 0) return 0;
  // The phase noise of one copy at the payload's step (the header's too).
  const double s = kTwoPi * std::sqrt(1.5) * sigma / (step * coded_step_factor(l.step_index));
  const double b = 1 - l.compensation;
  double ok = 1 - std::min(1.0, kCodedHeaderBits *
                                    conv_bit_error(binary_snr(s, 0, coded_header_copies(l.coefficients))));
  double pb = 0;
  if (l.convolutional) {
    pb = std::min(1.0, 8 * conv_bit_error(binary_snr(s, b, l.min_copies)));
  } else {
    const double ps = symbol_error(s, b, l.min_copies, l.symbol_bits);
    pb = 1 - std::pow(1 - ps, symbols_per_byte(l.symbol_bits));
  }
  for (int d : l.data_bytes) ok *= 1 - binomial_tail(d + kCodedParity, pb, kCodedParity / 2);
  return 1 - ok;
}

double quantization_sigma(int bits, double extent) {
  return extent / (std::ldexp(1.0, bits) - 1) / std::sqrt(12.0);
}

double coded_step_factor(int step_index) { return std::exp2(-step_index / 8.0); }

CodedSurvival coded_survival(const CodedLayout& l, double step, double size, double extent) {
  CodedSurvival s;
  if (!l.fits) return s;
  double lo = 0, hi = step;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (coded_failure_probability(l, step, mid) <= kFailureTarget ? lo : hi) = mid;
  }
  s.sigma = lo;
  s.noise_fraction = size > 0 ? std::sqrt(3.0) * lo / size : 0;
  for (int b = 1; b <= 30 && s.quantize_bits == 0; ++b)
    if (quantization_sigma(b, extent) <= lo) s.quantize_bits = b;
  return s;
}

int coded_min_index(double step_fraction) {
  if (!(step_fraction > 0)) return (1 << kCodedStepBits) - 1;
  const int k = static_cast<int>(std::ceil(8 * std::log2(kCodedTopStep / step_fraction) - 1e-9));
  return std::clamp(k, 0, (1 << kCodedStepBits) - 1);
}

int choose_step_index(const CodedLayout& l, double step, int bits, double extent, int min_index) {
  if (!l.fits) return -1;
  const double sigma = kDesignMargin * quantization_sigma(bits, extent);
  CodedLayout t = l;
  for (int k = (1 << kCodedStepBits) - 1; k >= min_index; --k) {
    t.step_index = k;
    if (coded_failure_probability(t, step, sigma) <= kFailureTarget) return k;
  }
  return -1;
}

bool choose_step(CodedLayout& l, double step, int bits, double extent, int min_index) {
  CodedLayout t = l;
  int best_index = -1;
  double best_compensation = 1, best_cost = INFINITY;
  for (int c = 20; c >= 11; --c) {
    t.compensation = c / 20.0;
    const int k = choose_step_index(t, step, bits, extent, min_index);
    if (k < 0) continue;
    const double cost = std::pow(t.compensation * coded_step_factor(k), 2);
    if (cost < best_cost) best_index = k, best_compensation = t.compensation, best_cost = cost;
  }
  l.step_index = best_index >= 0 ? best_index : std::clamp(min_index, 0, (1 << kCodedStepBits) - 1);
  l.compensation = best_compensation;
  return best_index >= 0;
}

int coded_capacity_at(int coefficients, double step, int bits, double extent, int min_index) {
  auto survives = [&](int L) {
    return choose_step_index(coded_layout(coefficients, L), step, bits, extent, min_index) >= 0;
  };
  if (!survives(0)) return 0;
  int lo = 0, hi = coded_capacity_bytes(coefficients);
  while (lo < hi) {
    const int mid = lo + (hi - lo + 1) / 2;
    if (survives(mid))
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

}  // namespace hwm
