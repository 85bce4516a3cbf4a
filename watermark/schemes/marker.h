// The common shape of the three marks inside the hierarchical pipeline (Fig. 2): each one sets the WCVs of
// its own level once the points of that level are final, then tells whether a candidate odd point keeps
// its mark, so that the storage-precision step can choose a representable point that does.
#pragma once

#include <utility>
#include <vector>

#include "wavelet/lazy_wavelet.h"

namespace hwm {

class LevelMarker {
 public:
  virtual ~LevelMarker() = default;
  virtual int level() const = 0;
  // Sets the WCVs of level() from the current (final) points of level() and coarser. The points of the
  // finer levels may be left stale (the smoothed robust mark synthesises trial states in place): the caller
  // synthesises them from level() afterwards, as embed_watermarks() does.
  virtual void embed(Hierarchy& h) = 0;
  virtual bool marked(int edge) const = 0;
  // Whether `odd_point` (the fine point of `edge`) still reads as the embedded mark.
  virtual bool keeps(const Hierarchy& h, int edge, const Vec3& odd_point) const = 0;
  // Whether, after embed(), every synthesised odd point is known to keep its mark when stored exactly (no
  // precision), so that keeps() need not be asked (the fragile mark's check cost 4 ms of 25).
  virtual bool reads_back_exactly() const { return false; }
  // WCV changes made by embed(), for the per-watermark displacement field.
  const std::vector<std::pair<int, Vec3>>& deltas() const { return deltas_; }

 protected:
  void set(Hierarchy& h, int edge, const Vec3& c) {
    deltas_.emplace_back(edge, c - h.details[level()].wcv[edge]);
    h.set_wcv(level(), edge, c);
  }
  std::vector<std::pair<int, Vec3>> deltas_;
};

// WCV of `edge` at `level` if its odd point were `p` (what an extractor reading the file computes).
inline Vec3 wcv_for(const Hierarchy& h, int level, int edge, const Vec3& p) { return p - predicted(h, level, edge); }

}  // namespace hwm
