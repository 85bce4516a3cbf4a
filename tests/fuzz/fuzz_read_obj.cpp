// libFuzzer target: the OBJ reader (docs/reliability.md).
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hwm::fuzz::read_both_ways(hwm::fuzz::as_view(data, size), "fuzz.obj");
  return 0;
}
