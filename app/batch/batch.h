// `hwm --batch JOB.json [--out DIR]`: load, embed, attack, extract, verify, measure and render through
// OSMesa with no display, then write summary.json. The job format is in docs/batch.md.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace hwm::app {

// Checks everything in a job that can be checked without its meshes (fields, types, parameters through the
// parameter table, payloads, remesh options, attacks, eval options, renders and the versions they name);
// throws InvalidParameter naming the job file and the field. run_batch calls it before reading or writing
// anything; the fuzz target fuzz_batch feeds it arbitrary JSON.
void check_batch_job(const nlohmann::json& job, const std::string& job_path);

// Returns the exit status; throws hwm::Error (or std::exception) with a message naming the job file.
int run_batch(const std::string& job_path, const std::string& out_override, bool quiet);

}  // namespace hwm::app
