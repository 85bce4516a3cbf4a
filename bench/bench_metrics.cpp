// Two-sided Hausdorff distance and MRMS at Metro's default density (10 x F samples each way) on a
// 65k-vertex pair: the Loop-subdivided bunny and a 0.25% noisy copy (issue: metrics). Reported per
// sample, on one thread and on every core. MSDM and MSDM2 on the 32k-vertex dragon and its smoothed copy
// (issue: MSDM equal to MEPP's; target: both within 2 s).
#include <benchmark/benchmark.h>

#include "attacks/attacks.h"
#include "bench_meshes.h"
#include "io/mesh_io.h"
#include "metrics/hausdorff.h"
#include "metrics/msdm.h"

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

const hwm::Mesh& dragon(bool smoothed) {
  static const hwm::Mesh a = hwm::read_mesh(std::string(HWM_SHARED_DIR) + "/meshes/reference/dragon.off");
  static const hwm::Mesh b = hwm::read_mesh(std::string(HWM_SHARED_DIR) + "/meshes/reference/dragon_smooth10.off");
  return smoothed ? b : a;
}

void BM_MsdmDragon(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(hwm::msdm(dragon(false), dragon(true)).msdm);
  state.counters["vertices"] = dragon(false).num_vertices();
}
BENCHMARK(BM_MsdmDragon)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Msdm2Dragon(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(hwm::msdm2(dragon(false), dragon(true)).msdm2);
  state.counters["vertices"] = dragon(false).num_vertices();
}
BENCHMARK(BM_Msdm2Dragon)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
