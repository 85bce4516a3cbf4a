// Lazy-wavelet analysis + synthesis (issue: foundation). Reports ns per vertex.
#include <benchmark/benchmark.h>

#include "bench_meshes.h"
#include "core/topology.h"
#include "wavelet/lazy_wavelet.h"

namespace {

void BM_AnalysisSynthesis(benchmark::State& state) {
  const hwm::Mesh& m = hwm::bench::bunny(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    hwm::Hierarchy h = hwm::analyze(m);
    h.synthesize(h.num_levels(), 0);
    benchmark::DoNotOptimize(h.levels[0].points.data());
  }
  state.counters["vertices"] = m.num_vertices();
  // Rate of vertices per second; ns per vertex = 1e9 / vertices_per_s.
  state.counters["vertices_per_s"] =
      benchmark::Counter(static_cast<double>(m.num_vertices()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_AnalysisSynthesis)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->MinTime(2.0)->Unit(benchmark::kMillisecond);

void BM_AnalysisOnly(benchmark::State& state) {
  const hwm::Mesh& m = hwm::bench::bunny(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(hwm::analyze(m).num_levels());
}
BENCHMARK(BM_AnalysisOnly)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_SynthesisOnly(benchmark::State& state) {
  const hwm::Mesh& m = hwm::bench::bunny(static_cast<int>(state.range(0)));
  hwm::Hierarchy h = hwm::analyze(m);
  for (auto _ : state) {
    h.synthesize(h.num_levels(), 0);
    benchmark::DoNotOptimize(h.levels[0].points.data());
  }
}
BENCHMARK(BM_SynthesisOnly)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// The half-edge connectivity of the bunny subdivided 0, 1 and 3 times (validation, analysis and the smoothed
// primitive each need it).
void BM_TopologyBuild(benchmark::State& state) {
  const hwm::Mesh& m = hwm::bench::bunny(static_cast<int>(state.range(0)));
  const bool check = state.range(1) != 0;
  for (auto _ : state) {
    hwm::Topology t;
    benchmark::DoNotOptimize(t.build(m.faces, m.num_vertices(), check).kind);
  }
  state.counters["vertices"] = m.num_vertices();
}
BENCHMARK(BM_TopologyBuild)->Args({1, 0})->Args({1, 1})->Args({3, 0})->Unit(benchmark::kMillisecond);

}  // namespace
