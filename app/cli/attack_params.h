// The attack options of `hwm attack`, of --batch jobs and of `hwm eval` grids, parsed by one function from
// either command-line options or a JSON object whose keys are the option names ("noise", "local-pull", ...).
#pragma once

#include <nlohmann/json.hpp>

#include "attacks/attacks.h"
#include "cli/args.h"

namespace hwm::cli {

AttackOptions parse_attack(Args& args);
// `where` names the job or file for error messages.
AttackOptions attack_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json attack_to_json(const AttackOptions& a);

// The option names that take no value (for Args).
const std::set<std::string>& attack_flags();

}  // namespace hwm::cli
