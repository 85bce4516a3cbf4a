// The smoothed robust primitive (beyond the paper, docs/robust_sync.md). The paper quantises the norm of
// each coarsest WCV, c = v_odd - (v_a + v_b) / 2, read from three single vertices of the dense mesh. Here the
// three points are replaced by the means of the dense mesh's vertices within `rings` rings of each:
//   cbar = mean(ball(odd)) - (mean(ball(a)) + mean(ball(b))) / 2,
// and |cbar| is quantised. Noise, coordinate quantisation and the fine-scale part of smoothing average out
// over the balls, while the mark's own displacement (the lazy wavelet's hat function, spread over 2^(J-1)
// dense edges around the odd vertex) mostly does not: moving c by t along cbar moves |cbar| by gain * t.
// The balls and gains depend on connectivity only.
#pragma once

#include <array>
#include <utility>
#include <vector>

#include "wavelet/lazy_wavelet.h"

namespace hwm {

// Rings used when the option asks for the automatic choice: 3/8 of the 2^(J-1) dense edges from an odd
// vertex of the coarsest level to its ends, for J >= 4; none (the paper's primitive) below, where the balls
// would reach the ends' hat functions and lose more mark than attack.
int auto_smoothing_rings(int levels);

// The smallest gain a Jacobi step divides by, and the smallest mean gain plan_robust accepts (more rings than
// the hat's reach leave the mark almost no effect on the primitive; docs/robust_sync.md).
constexpr double kMinSmoothedGain = 0.1;

class SmoothedPrimitive {
 public:
  // For the edges of the coarsest level of `h` (J >= 1), balls of `rings` >= 1 rings on level 0.
  SmoothedPrimitive(const Hierarchy& h, int rings);
  int rings() const { return rings_; }
  // cbar of every edge from the dense points (each ball's mean computed once, though balls are shared).
  std::vector<Vec3> vectors(const std::vector<Vec3>& dense) const;
  // The dense vertices vectors() reads, increasing (about half of level 0 with the automatic rings).
  const std::vector<int>& dense_vertices() const { return dense_; }
  // d|cbar| / dt for the WCV moved by t along cbar, from the hat function alone (crosstalk from the
  // neighbouring edges' moves left out); exact dyadic sums, so independent of element order.
  double gain(int edge) const { return gain_[edge]; }
  // Mean gain over all edges, summed in sorted order (so independent of element order).
  double mean_gain() const { return mean_gain_; }

 private:
  // The construction's steps (robust_primitive.cpp).
  std::vector<int> make_keys(const Hierarchy& h);
  void grow_balls(const Hierarchy& h, const std::vector<int>& key_vertex);
  std::vector<std::vector<std::pair<int, double>>> pull_back_balls(const Hierarchy& h) const;
  void compute_gains(const Hierarchy& h, const std::vector<std::vector<std::pair<int, double>>>& pulled);
  int rings_ = 0;
  std::vector<int> ball_offset_, ball_vertex_;  // per key (a dense vertex used by some edge), CSR
  std::vector<int> dense_;                      // every ball vertex once, increasing
  std::vector<std::array<int, 3>> keys_;        // per edge: keys of the odd vertex and of the two ends
  std::vector<double> gain_;
  double mean_gain_ = 1;
};

}  // namespace hwm
