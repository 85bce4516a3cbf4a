// Remeshing the 37k-vertex bunny (../shared/meshes/irregular/cgal_bunny00.off) to J = 5 over 200 base
// vertices (about 205k vertices), issue "remesher".
#include <benchmark/benchmark.h>

#include "bench_meshes.h"
#include "remesh/remesher.h"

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

}  // namespace
