// libFuzzer target: arbitrary JSON as a batch job (`hwm --batch JOB.json`, docs/batch.md), through the
// check run_batch makes before it reads or writes anything (fields, types, parameters, payloads, remesh
// options, attacks, eval options, renders and the versions they name), docs/reliability.md.
#include <nlohmann/json.hpp>

#include "batch/batch.h"
#include "core/error.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    hwm::app::check_batch_job(j, "fuzz.json");
  } catch (const hwm::InvalidParameter&) {
  } catch (const nlohmann::json::exception&) {
  }
  return 0;
}
