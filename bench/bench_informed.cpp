// Informed extraction (issue 18): a 65k-vertex reference against a 7k-vertex decimated, reordered, moved
// suspect, registration and resampling included, beside the blind extraction of the reference itself.
#include <benchmark/benchmark.h>

#include "attacks/attacks.h"
#include "bench_meshes.h"
#include "informed/informed.h"
#include "schemes/hierarchical.h"

namespace {

struct Setup {
  hwm::Mesh reference, suspect;
  hwm::WatermarkParams params;
  hwm::Keys keys = hwm::Keys::from_passphrase("bench informed");
};

const Setup& setup() {
  static const Setup s = [] {
    Setup r;
    r.params.max_levels = 4;  // the bunny subdivided once (65538 vertices) at J = 4: 768 coarsest edges
    hwm::Hierarchy h = hwm::analyze(hwm::bench::bunny(1), hwm::analysis_options(r.params));
    hwm::EmbedRequest req;
    req.robust = hwm::bits_from_hex("c0ffee0123456789");
    hwm::embed_watermarks(h, req, r.keys, r.params);
    r.reference = hwm::bench::bunny(1);
    r.reference.points = h.levels[0].points;
    hwm::AttackOptions o;
    o.reorder = o.similarity = true;
    o.precision = 7;
    r.suspect = hwm::apply_attacks(hwm::decimate_to(r.reference, 7000), o).mesh;
    return r;
  }();
  return s;
}

void BM_InformedExtract(benchmark::State& state) {
  const Setup& s = setup();
  const hwm::Hierarchy h = hwm::analyze(s.reference, hwm::analysis_options(s.params));
  bool intact = false;
  double registration = 0, resampling = 0, detection = 0;
  int symmetries = 0, refined = 0;
  for (auto _ : state) {
    const hwm::InformedExtraction x = hwm::extract_informed(s.suspect, s.reference, h, s.keys, s.params, 64);
    intact = x.robust && x.robust->intact;
    registration += x.registration_ms, resampling += x.resampling_ms, detection += x.detection_ms;
    symmetries = static_cast<int>(x.registration.symmetries.size()), refined = x.registration.poses_refined;
    benchmark::DoNotOptimize(intact);
  }
  // Where the time goes, per extraction (ms).
  const double n = static_cast<double>(state.iterations());
  state.counters["registration_ms"] = registration / n;
  state.counters["resampling_ms"] = resampling / n;
  state.counters["detection_ms"] = detection / n;
  state.counters["symmetries"] = symmetries;  // found on the reference (none on the bunny)
  state.counters["poses_refined"] = refined;
  state.counters["reference_vertices"] = s.reference.num_vertices();
  state.counters["suspect_vertices"] = s.suspect.num_vertices();
  state.counters["intact"] = intact;
}
BENCHMARK(BM_InformedExtract)->Unit(benchmark::kMillisecond);

// The same, the reference's analysis included (what `hwm extract --reference` does after reading the files).
void BM_InformedExtractWithAnalysis(benchmark::State& state) {
  const Setup& s = setup();
  for (auto _ : state) {
    const hwm::Hierarchy h = hwm::analyze(s.reference, hwm::analysis_options(s.params));
    benchmark::DoNotOptimize(hwm::extract_informed(s.suspect, s.reference, h, s.keys, s.params, 64).matched);
  }
}
BENCHMARK(BM_InformedExtractWithAnalysis)->Unit(benchmark::kMillisecond);

// The blind extraction of the undamaged reference, analysis included: the yardstick.
void BM_BlindExtractReference(benchmark::State& state) {
  const Setup& s = setup();
  for (auto _ : state) {
    const hwm::Hierarchy h = hwm::analyze(s.reference, hwm::analysis_options(s.params));
    benchmark::DoNotOptimize(hwm::extract_robust(h, 64, s.keys, s.params.robust).intact);
  }
}
BENCHMARK(BM_BlindExtractReference)->Unit(benchmark::kMillisecond);

}  // namespace
