// Whole hwm processes, as a user runs them (issue: speed): `hwm normalize`, `hwm info`, `hwm embed` (all
// three marks), `hwm extract` and `hwm verify` on the 16k bunny Loop-subdivided 0, 1, 3 and 4 times (16k, 65k,
// 1M and 4.2M vertices; OFF files of 1 to 440 MB), beside OpenMesh 9's own read + write of the 65k file in the
// same run (BM_ReadWrite_OpenMesh in bench_io.cpp). Each iteration starts the process (under GNU time),
// which reads, works, writes atomically and exits; the counters give its peak resident memory, the bytes per
// vertex and the microseconds per vertex, to check that both grow linearly; BM_Process_EmbedOverNormalize_hwm
// runs normalize and embed in pairs for their ratio. The paper's times for a 70k-vertex Rabbit: 26.3 s to embed, 8.33 s to extract (34.6 s in all).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_meshes.h"

namespace {

struct Run {
  double seconds = 0;
  long peak_kb = 0;
};

// The peak resident memory comes from GNU time's report on its own child: a child forked or spawned from
// this process would start its high-water mark at this process's size (Linux keeps it across exec).
Run run(const std::string& command) {
  const std::string report = (std::filesystem::temp_directory_path() / "hwm_bench_process_rss.txt").string();
  const std::string quiet = "/usr/bin/time -f %M -o " + report + " " + command + " > /dev/null 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  if (std::system(quiet.c_str()) != 0) throw std::runtime_error("failed: " + command);
  Run r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ifstream f(report);
  f >> r.peak_kb;
  return r;
}

const std::string kEmbedOptions = " --key bench --robust c0ffee0123456789 --hc-text 'benchmark payload for the "
                                  "high-capacity mark' --fragile";

std::string levels(int extra) { return " --max-levels " + std::to_string(4 + extra); }

const std::string& marked_file(int extra) {
  static std::map<int, std::string> cache;
  auto it = cache.find(extra);
  if (it == cache.end()) {
    const std::string p = hwm::bench::bunny_file(extra) + ".marked.off";
    run(std::string(HWM_EXE) + " embed " + hwm::bench::bunny_file(extra) + " " + p + kEmbedOptions + levels(extra));
    it = cache.emplace(extra, p).first;
  }
  return it->second;
}

// One process per iteration, timed by the benchmark's manual timer; the counters from the last one. At 1M
// vertices and more, one run comes first, untimed, and its time is the `cold_ms` counter: the first process
// after a large file was written (or after another command's large heap was freed) pays the kernel's
// compaction for huge pages, up to a second at 4.2M, which the next run does not.
void measure(benchmark::State& state, const std::string& command, int extra) {
  Run last;
  if (extra >= 3) state.counters["cold_ms"] = run(command).seconds * 1e3;
  for (auto _ : state) {
    last = run(command);
    state.SetIterationTime(last.seconds);
  }
  const double v = hwm::bench::bunny(extra).num_vertices();
  state.counters["vertices"] = v;
  state.counters["peak_MB"] = last.peak_kb / 1024.0;
  state.counters["bytes_per_vertex"] = last.peak_kb * 1024.0 / v;
  state.counters["us_per_vertex"] = last.seconds * 1e6 / v;
}

void BM_Process_Normalize_hwm(benchmark::State& state) {
  const int extra = static_cast<int>(state.range(0));
  const std::string& in = hwm::bench::bunny_file(extra);
  measure(state, std::string(HWM_EXE) + " normalize " + in + " " + in + ".normalized.off", extra);
  state.counters["MB"] = std::filesystem::file_size(in) / 1e6;
}

void BM_Process_Info_hwm(benchmark::State& state) {
  const int extra = static_cast<int>(state.range(0));
  measure(state, std::string(HWM_EXE) + " info " + hwm::bench::bunny_file(extra), extra);
}

void BM_Process_Embed_hwm(benchmark::State& state) {
  const int extra = static_cast<int>(state.range(0));
  const std::string& in = hwm::bench::bunny_file(extra);
  measure(state, std::string(HWM_EXE) + " embed " + in + " " + in + ".embedded.off" + kEmbedOptions + levels(extra),
          extra);
}

void BM_Process_Extract_hwm(benchmark::State& state) {
  const int extra = static_cast<int>(state.range(0));
  measure(state, std::string(HWM_EXE) + " extract " + marked_file(extra) + " --key bench" + levels(extra), extra);
}

void BM_Process_Verify_hwm(benchmark::State& state) {
  const int extra = static_cast<int>(state.range(0));
  measure(state, std::string(HWM_EXE) + " verify " + marked_file(extra) + " --key bench" + levels(extra), extra);
}

// The "hwm embed within 1.3x of hwm normalize on the same file", in pairs: each iteration runs
// normalize, then embed (the iteration's time), so that both see the same state of a machine that drifts by
// more than the difference; `ratio` is the median of the per-pair ratios, `normalize_ms` and `embed_ms`
// the medians (30 pairs).
void BM_Process_EmbedOverNormalize_hwm(benchmark::State& state) {
  const int extra = static_cast<int>(state.range(0));
  const std::string& in = hwm::bench::bunny_file(extra);
  const std::string normalize = std::string(HWM_EXE) + " normalize " + in + " " + in + ".normalized.off";
  const std::string embed =
      std::string(HWM_EXE) + " embed " + in + " " + in + ".embedded.off" + kEmbedOptions + levels(extra);
  std::vector<double> n, e, r;
  for (auto _ : state) {
    n.push_back(run(normalize).seconds);
    e.push_back(run(embed).seconds);
    r.push_back(e.back() / n.back());
    state.SetIterationTime(e.back());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  state.counters["ratio"] = median(r);
  state.counters["normalize_ms"] = median(n) * 1e3;
  state.counters["embed_ms"] = median(e) * 1e3;
}
BENCHMARK(BM_Process_EmbedOverNormalize_hwm)->Unit(benchmark::kMillisecond)->UseManualTime()->Arg(0)->Arg(1)->Iterations(30);

// 16k and 65k vertices as often as the benchmark likes; 1M three times and 4.2M twice (seconds each).
#define HWM_PROCESS_BENCHMARK(f)                                                                      \
  BENCHMARK(f)->Unit(benchmark::kMillisecond)->UseManualTime()->Arg(0)->Arg(1);                        \
  BENCHMARK(f)->Unit(benchmark::kMillisecond)->UseManualTime()->Arg(3)->Iterations(3);                 \
  BENCHMARK(f)->Unit(benchmark::kMillisecond)->UseManualTime()->Arg(4)->Iterations(2)

HWM_PROCESS_BENCHMARK(BM_Process_Normalize_hwm);
HWM_PROCESS_BENCHMARK(BM_Process_Info_hwm);
HWM_PROCESS_BENCHMARK(BM_Process_Embed_hwm);
HWM_PROCESS_BENCHMARK(BM_Process_Extract_hwm);
HWM_PROCESS_BENCHMARK(BM_Process_Verify_hwm);

}  // namespace
