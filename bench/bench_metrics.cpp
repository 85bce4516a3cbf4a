// Two-sided Hausdorff distance and MRMS at Metro's default density (10 x F samples each way) on a
// 65k-vertex pair: the Loop-subdivided bunny and a 0.25% noisy copy (issue: metrics). Reported per
// sample, on one thread and on every core.
#include <benchmark/benchmark.h>

#include "attacks/attacks.h"
#include "bench_meshes.h"
#include "metrics/hausdorff.h"

namespace {

const hwm::Mesh& noisy(int extra) {
  static std::map<int, hwm::Mesh> cache;
  auto it = cache.find(extra);
  if (it == cache.end()) {
    hwm::AttackOptions o;
    o.noise = 0.0025;
    it = cache.emplace(extra, hwm::apply_attacks(hwm::bench::bunny(extra), o).mesh).first;
  }
  return it->second;
}

void BM_HausdorffMetroDefault(benchmark::State& state) {
  const hwm::Mesh& a = hwm::bench::bunny(1);
  const hwm::Mesh& b = noisy(1);
  hwm::DistanceOptions o;
  o.threads = static_cast<int>(state.range(0));
  o.vertex_fields = false;
  long long samples = 0;
  for (auto _ : state) {
    const hwm::MeshDistance d = hwm::mesh_distance(a, b, o);
    benchmark::DoNotOptimize(d.hd);
    samples = d.ab.samples + d.ba.samples;
  }
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["s_per_sample"] = benchmark::Counter(static_cast<double>(samples) * state.iterations(),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["vertices"] = a.num_vertices();
}
BENCHMARK(BM_HausdorffMetroDefault)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
