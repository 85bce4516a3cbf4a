// Watermark parameters from the command line and from --params FILE.json (no secrets in it), and the
// key from --key or --key-file, all read and range-checked through the library's parameter table
// (schemes/parameters.h, docs/parameters.md).
#pragma once

#include <nlohmann/json.hpp>

#include "cli/args.h"
#include "keys/keys.h"
#include "schemes/hierarchical.h"
#include "schemes/parameters.h"

namespace hwm::cli {


// Reads --params first, then lets individual options override it.
WatermarkParams parse_params(Args& args);
Keys parse_key(Args& args);
nlohmann::json params_to_json(const WatermarkParams& p);
// What --save-params and the viewer's "Save params" write: the parameters, and the fragile steps an
// embedding used when given.
nlohmann::json saved_params_json(const WatermarkParams& p, const FragileSteps* steps);
// Reads a parameters file (--params, the viewer's "Load params") into `p`; InvalidParameter names the file.
void params_from_file(const std::string& path, WatermarkParams& p);
void params_from_json(const nlohmann::json& j, WatermarkParams& p, const std::string& source);
FragileSteps fragile_steps_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace hwm::cli
