// libFuzzer target: the parameters file (`--params FILE.json`, the same keys as --save-params writes), through
// the same functions as the CLI, the batch and the viewer, and the fragile steps beside it (docs/reliability.md).
#include <nlohmann/json.hpp>

#include "cli/params.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    hwm::WatermarkParams p;
    hwm::cli::params_from_json(j, p, "fuzz.json");
    (void)hwm::cli::params_to_json(p);
  } catch (const hwm::Error&) {
  }
  try {
    (void)hwm::cli::fragile_steps_from_json(j, "fuzz.json");
  } catch (const hwm::Error&) {
  }
  return 0;
}
