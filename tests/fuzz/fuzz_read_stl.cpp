// libFuzzer target: the STL reader (docs/reliability.md).
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hwm::fuzz::read_both_ways(hwm::fuzz::as_view(data, size), "fuzz.stl");
  return 0;
}
