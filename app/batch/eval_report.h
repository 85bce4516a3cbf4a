// Writing an evaluation (watermark/eval/evaluation.h): results.csv, results.json, results.md laid out like the
// paper's Tables III-VI, roc.csv and roc.png. Shared by `hwm eval` and the "eval" kind of --batch jobs.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "engine/image.h"
#include "eval/evaluation.h"

namespace hwm::app {

// Writes every file into `dir` (created); returns results.json's content.
nlohmann::json write_eval_report(const EvalResult& r, const EvalOptions& o, const std::string& mesh_name,
                                 const std::string& dir);

// roc.png: P_fn against P_fp on log-log axes, one curve per attack, labelled axes and a legend with the EERs.
engine::Image roc_plot(const std::vector<RocCurve>& curves);

// Options from a JSON object (the --batch "eval" field): roc, roc_runs, benchmark, threads.
void eval_options_from_json(const nlohmann::json& j, EvalOptions& o, const std::string& where);

}  // namespace hwm::app
