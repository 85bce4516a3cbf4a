// libFuzzer target: gzip inflation with its bomb limit, then the OFF reader (docs/reliability.md).
#include "fuzz_common.h"
#include "io/atomic_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const std::string text = hwm::inflate_gzip(hwm::fuzz::as_view(data, size), "fuzz.off.gz");
    hwm::fuzz::read_both_ways(text, "fuzz.off");
  } catch (const hwm::Error&) {
  }
  return 0;
}
