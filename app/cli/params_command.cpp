// hwm params [--markdown | --json]: the parameter table of the library (schemes/parameters.h), from which
// docs/parameters.md's table is generated and against which every entry point checks its values.
#include <cstdio>
#include <sstream>

#include "cli/command_table.h"
#include "cli/commands.h"
#include "core/error.h"
#include "schemes/parameters.h"

namespace hwm::cli {

using nlohmann::json;

namespace {
const char* type_name(ParamSpec::Type t) {
  switch (t) {
    case ParamSpec::Type::kReal: return "number";
    case ParamSpec::Type::kInt: return "integer";
    case ParamSpec::Type::kBool: return "boolean";
    case ParamSpec::Type::kChoice: return "choice";
  }
  return "?";
}
}  // namespace

int cmd_params(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "markdown"});
  if (!args.positionals().empty()) throw usage_error("params");
  const bool as_json = args.flag("json"), markdown = args.flag("markdown");
  args.finish();
  if (markdown) {
    print(parameters_markdown());
    return 0;
  }
  json list = json::array();
  std::ostringstream o;
  for (const ParamSpec& p : parameter_table()) {
    json e = {{"key", p.key},        {"option", p.flag.empty() ? json(nullptr) : json("--" + p.flag)},
              {"symbol", p.symbol},  {"label", p.label},
              {"type", type_name(p.type)}, {"range", parameter_range(p)},
              {"default", parameter_default(p)}, {"unit", p.unit},
              {"help", p.help}};
    if (p.type == ParamSpec::Type::kReal || p.type == ParamSpec::Type::kInt) {
      e["min"] = p.lo, e["max"] = p.hi, e["min_open"] = p.lo_open, e["max_open"] = p.hi_open;
      e["special"] = p.special ? json(*p.special) : json(nullptr);
      if (p.special) e["special_meaning"] = p.special_meaning;
    }
    if (p.type == ParamSpec::Type::kChoice) e["choices"] = p.choices;
    list.push_back(e);
    o << "  " << p.key << (p.flag.empty() ? "" : " (--" + p.flag + ")") << ": " << parameter_range(p) << ", default "
      << parameter_default(p) << (p.unit.empty() ? "" : " " + p.unit) << "\n      " << p.help << "\n";
  }
  if (as_json) print(json{{"parameters", list}}.dump(2) + "\n");
  else print(o.str());
  return 0;
}

}  // namespace hwm::cli
