// libFuzzer target: arbitrary JSON as a GUI script (`hwm --script ACTIONS.json`, docs/viewer.md), through
// the check the viewer makes before it runs any action (docs/reliability.md).
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "fuzz_common.h"
#include "viewer/script.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    hwm::app::check_viewer_script(j, "fuzz.json");
  } catch (const hwm::InvalidParameter&) {
  } catch (const nlohmann::json::exception&) {
  }
  return 0;
}
