// `hwm --batch JOB.json [--out DIR]`: load, embed, attack, extract, verify, measure and render through
// OSMesa with no display, then write summary.json. The job format is in docs/batch.md.
#pragma once

#include <string>

namespace hwm::app {

// Returns the exit status; throws hwm::Error (or std::exception) with a message naming the job file.
int run_batch(const std::string& job_path, const std::string& out_override, bool quiet);

}  // namespace hwm::app
