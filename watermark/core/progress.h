// Progress reporting and cooperative cancellation for long work (embedding, attacks, evaluation).
// Work calls check() at consistent points; the UI thread reads fraction() and requests a stop through
// the std::stop_source that owns the token (OpenMesh decimater Observer::abort() style).
#pragma once

#include <atomic>
#include <stop_token>
#include <string>

#include "core/error.h"

namespace hwm {

class Progress {
 public:
  Progress() = default;
  explicit Progress(std::stop_token token) : token_(std::move(token)) {}

  // Sets the fraction done (0..1, within the current range) and throws Cancelled when a stop was requested.
  void update(double fraction) {
    fraction_.store(lo_ + span_ * fraction, std::memory_order_relaxed);
    check();
  }
  // Maps the updates of a part of the work (0..1) onto [lo, hi] of the whole, for work that runs another
  // piece of work several times (the remesher's search over base sizes); set_range(0, 1) ends it.
  void set_range(double lo, double hi) { lo_ = lo, span_ = hi - lo; }
  void check() const {
    if (token_.stop_requested()) throw Cancelled();
  }
  double fraction() const { return fraction_.load(std::memory_order_relaxed); }
  // The step a job is in ("attacking", "measuring", "extracting"), for the progress line; a string literal.
  void phase(const char* name) { phase_.store(name, std::memory_order_relaxed); }
  const char* phase_name() const { return phase_.load(std::memory_order_relaxed); }
  bool stop_requested() const { return token_.stop_requested(); }

 private:
  std::stop_token token_;
  std::atomic<double> fraction_{0.0};
  std::atomic<const char*> phase_{""};
  double lo_ = 0, span_ = 1;  // written only by the working thread
};

// For callers that need no progress: a Progress that never stops.
inline Progress& null_progress() {
  thread_local Progress p;
  return p;
}

}  // namespace hwm
