// The one table of the watermark parameters: for each, the key of parameter files, batch jobs and
// GUI scripts, the command-line option, the paper's symbol, the type, the accepted range (and the one value
// outside it that means "automatic" or "off"), the default, the unit and the help text. The command line,
// params files, batch jobs, the viewer's fields and tooltips and docs/parameters.md (`hwm params
// --markdown`) all read and check their values through it, so every out-of-range value is refused with the
// same message naming the parameter and its range, before any computation. The library entry points check
// the whole set again (validate_parameters), so a caller of the library gets the same errors.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "schemes/hierarchical.h"

namespace hwm {

struct ParamSpec {
  enum class Type { kReal, kInt, kBool, kChoice };
  std::string key;     // params files, batch "params", GUI scripts
  std::string flag;    // command-line option without "--" (empty: none of its own)
  std::string symbol;  // the paper's symbol, or "-"
  std::string label;   // the viewer's field
  Type type = Type::kReal;
  double lo = 0, hi = 0;              // kReal / kInt: the range
  bool lo_open = false, hi_open = false;
  std::optional<double> special;      // a value outside the range with a meaning (-1: automatic, 0: off)
  std::string special_meaning;
  std::vector<std::string> choices;   // kChoice ("digits:N"-style patterns are checked by the setter)
  std::string unit;
  std::string help;
  std::function<double(const WatermarkParams&)> get;             // kReal / kInt / kBool (0 or 1)
  std::function<void(WatermarkParams&, double)> set;
  std::function<std::string(const WatermarkParams&)> get_text;   // kChoice
  std::function<void(WatermarkParams&, const std::string&, const std::string& where)> set_text;
};

const std::vector<ParamSpec>& parameter_table();
const ParamSpec* find_parameter(const std::string& key);        // by key
const ParamSpec* find_parameter_flag(const std::string& flag);  // by command-line option (without "--")

// "an integer from 2 to 100000", "a number in (0, 1]", "-1 (automatic) or an integer from 2 to 30", ...
std::string parameter_range(const ParamSpec& p);
// The default, as text ("40", "0.5", "topology").
std::string parameter_default(const ParamSpec& p);
// Empty when `v` is accepted, else "G must be an integer from 2 to 100000, not 0".
std::string check_parameter(const ParamSpec& p, double v, const std::string& name = "");
// Sets a numeric or boolean parameter; throws InvalidParameter("WHERE: NAME must be RANGE, not V") when it is
// out of range (NAME: the key, or the option the user typed, such as "--G").
void set_parameter(WatermarkParams& s, const ParamSpec& p, double v, const std::string& where, const std::string& name = "");
// Parses `text` by the parameter's type (a number, an integer, true/false, a choice) and sets it.
void set_parameter_text(WatermarkParams& s, const ParamSpec& p, const std::string& text, const std::string& where,
                        const std::string& name = "");
// The current value as text.
std::string parameter_text(const WatermarkParams& s, const ParamSpec& p);

// Every parameter of `s` outside its range, as (key, message); empty when all are accepted.
std::vector<std::pair<std::string, std::string>> parameter_problems(const WatermarkParams& s);
// Throws InvalidParameter for the first parameter out of range (`where` prefixes the message).
void validate_parameters(const WatermarkParams& s, const std::string& where = "");

// docs/parameters.md's table, generated from this one (`hwm params --markdown`).
std::string parameters_markdown();

}  // namespace hwm
