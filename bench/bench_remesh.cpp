// Remeshing the 37k-vertex bunny (../shared/meshes/irregular/cgal_bunny00.off) to J = 5 over 200 base
// vertices (about 205k vertices), issue "remesher"; and 50k-vertex inputs of the stress catalogue (the
// camel-like quadruped and the held-out standing figure) to J = 4 over 200 (issue 23: within 20 s).
#include <benchmark/benchmark.h>

#include "bench_meshes.h"
#include "remesh/remesher.h"
#include "remesh/stress_shapes.h"

namespace {

void BM_RemeshBunny37kToJ5(benchmark::State& state) {
  const hwm::Mesh& in = hwm::bench::shared_mesh("irregular/cgal_bunny00.off");
  hwm::RemeshOptions o;
  o.levels = static_cast<int>(state.range(0));
  hwm::RemeshReport r;
  for (auto _ : state) {
    const hwm::Mesh out = hwm::remesh(in, o, &r);
    benchmark::DoNotOptimize(out.points.data());
  }
  state.counters["vertices"] = r.vertices;
  state.counters["hd_percent"] = 100 * r.hd_relative;
  state.counters["rms_percent"] = 100 * r.rms_relative;
  state.counters["flipped"] = r.flipped;
}
BENCHMARK(BM_RemeshBunny37kToJ5)->Arg(5)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

void BM_RemeshStress50kToJ4(benchmark::State& state, const char* shape) {
  const hwm::Mesh in = hwm::make_stress_shape(shape, 50000);
  hwm::RemeshOptions o;
  o.levels = 4;
  hwm::RemeshReport r;
  for (auto _ : state) {
    const hwm::Mesh out = hwm::remesh(in, o, &r);
    benchmark::DoNotOptimize(out.points.data());
  }
  state.counters["input_vertices"] = in.num_vertices();
  state.counters["vertices"] = r.vertices;
  state.counters["hd_percent"] = 100 * r.hd_relative;
  state.counters["rms_percent"] = 100 * r.rms_relative;
  state.counters["flipped"] = r.flipped;
  state.counters["min_angle"] = r.min_angle_deg;
  state.counters["targets_met"] = r.targets_met();
}
BENCHMARK_CAPTURE(BM_RemeshStress50kToJ4, quadruped, "quadruped")->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(BM_RemeshStress50kToJ4, figure, "figure")->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
