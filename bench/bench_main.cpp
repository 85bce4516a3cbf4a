#include <benchmark/benchmark.h>
#include <malloc.h>

int main(int argc, char** argv) {
  // As in the hwm executable (app/main.cpp): keep freed large blocks in the heap instead of returning them
  // to the kernel, so repeated analyses do not pay first-touch page faults on every call.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
