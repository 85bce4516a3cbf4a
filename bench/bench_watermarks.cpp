// Embedding all three marks and extracting all three, wavelet analysis included (issue: watermarks).
#include <benchmark/benchmark.h>

#include "bench_meshes.h"
#include "schemes/hierarchical.h"

namespace {

hwm::EmbedRequest request() {
  hwm::EmbedRequest r;
  r.robust = hwm::bits_from_hex("c0ffee0123456789");
  const std::string text = "benchmark payload for the high-capacity mark";
  r.high_capacity = std::vector<std::uint8_t>(text.begin(), text.end());
  r.fragile = true;
  return r;
}

// Parameters and analysis depth for the bunny subdivided `extra` times (J = 4 + extra).
hwm::WatermarkParams params_for(int extra) {
  hwm::WatermarkParams p;
  p.max_levels = 4 + extra;
  return p;
}


// Arg: Loop subdivisions of the 16k bunny analysed to J = 4 + extra (16k, 65k, 262k, 1M vertices).
void BM_EmbedAll(benchmark::State& state) {
  const int extra = static_cast<int>(state.range(0));
  const hwm::Mesh& m = hwm::bench::bunny(extra);
  const hwm::WatermarkParams p = params_for(extra);
  const hwm::Keys k = hwm::Keys::from_passphrase("bench");
  const hwm::EmbedRequest req = request();
  for (auto _ : state) {
    hwm::Hierarchy h = hwm::analyze(m, hwm::analysis_options(p));
    benchmark::DoNotOptimize(hwm::embed_watermarks(h, req, k, p).total_displacement.max);
  }
  state.counters["vertices"] = m.num_vertices();
}
BENCHMARK(BM_EmbedAll)->Arg(0)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

// bunny(extra) carrying the three marks of request() under the key "bench".
hwm::Mesh marked_bunny(int extra, const hwm::WatermarkParams& p) {
  hwm::Hierarchy h = hwm::analyze(hwm::bench::bunny(extra), hwm::analysis_options(p));
  hwm::embed_watermarks(h, request(), hwm::Keys::from_passphrase("bench"), p);
  hwm::Mesh marked = hwm::bench::bunny(extra);
  marked.points = h.levels[0].points;
  return marked;
}

void BM_ExtractAll(benchmark::State& state) {
  const int extra = static_cast<int>(state.range(0));
  const hwm::Mesh& m = hwm::bench::bunny(extra);
  const hwm::WatermarkParams p = params_for(extra);
  const hwm::Keys k = hwm::Keys::from_passphrase("bench");
  const hwm::AnalysisOptions ao = hwm::analysis_options(p);
  const hwm::Mesh marked = marked_bunny(extra, p);
  for (auto _ : state) {
    const hwm::Hierarchy x = hwm::analyze(marked, ao);
    const hwm::Extraction e = hwm::extract_watermarks(x, k, p, 64);  // the three readings, as `hwm extract` does
    benchmark::DoNotOptimize(e.robust->bits.data());
    benchmark::DoNotOptimize(e.fragile.valid_vertices);
  }
  state.counters["vertices"] = m.num_vertices();
}
BENCHMARK(BM_ExtractAll)->Arg(0)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

// The stages of BM_ExtractAll one by one on the marked 65k bunny (J = 5): where the extraction's time goes.
// Arg: 0 analysis, 1 robust reading, 2 high-capacity reading, 3 fragile verification.
void BM_ExtractStage(benchmark::State& state) {
  const int stage = static_cast<int>(state.range(0));
  const hwm::WatermarkParams p = params_for(1);
  const hwm::Keys k = hwm::Keys::from_passphrase("bench");
  const hwm::AnalysisOptions ao = hwm::analysis_options(p);
  const hwm::Mesh marked = marked_bunny(1, p);
  const hwm::Hierarchy x = hwm::analyze(marked, ao);
  for (auto _ : state) {
    switch (stage) {
      case 0: benchmark::DoNotOptimize(hwm::analyze(marked, ao).levels.size()); break;
      case 1: benchmark::DoNotOptimize(hwm::extract_robust(x, 64, k, p.robust).bits.data()); break;
      case 2: benchmark::DoNotOptimize(hwm::extract_high_capacity(x, k, p.hc).payload.intact); break;
      default: benchmark::DoNotOptimize(hwm::verify_fragile(x, k, p.fragile).valid_vertices); break;
    }
  }
  state.SetLabel(stage == 0 ? "analysis" : stage == 1 ? "robust" : stage == 2 ? "high-capacity" : "fragile");
}
BENCHMARK(BM_ExtractStage)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

}  // namespace
