#include "cli/params.h"

#include <cmath>
#include <fstream>

#include "core/error.h"
#include "report/reports.h"

namespace hwm::cli {

nlohmann::json params_to_json(const WatermarkParams& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const ParamSpec& spec : parameter_table()) {
    if (spec.type == ParamSpec::Type::kChoice) j[spec.key] = spec.get_text(p);
    else if (spec.type == ParamSpec::Type::kBool) j[spec.key] = spec.get(p) != 0;
    else if (spec.type == ParamSpec::Type::kInt) j[spec.key] = static_cast<long long>(spec.get(p));
    else j[spec.key] = spec.get(p);
  }
  return j;
}

FragileSteps fragile_steps_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw InvalidParameter(source + ": fragile_steps must be an object", "fragile_steps");
  FragileSteps s;
  for (const auto& [k, v] : j.items()) {
    if (k == "storage") {
      if (!v.is_string()) throw InvalidParameter(source + ": fragile_steps.storage must be a string", "fragile_steps.storage");
      s.storage = v.get<std::string>();
      continue;
    }
    if (!v.is_number()) throw InvalidParameter(source + ": fragile_steps." + k + " must be a number", "fragile_steps." + k);
    const double x = v.get<double>();
    if (k == "delta_theta") s.delta_theta = x;
    else if (k == "delta_r") s.delta_r = x;
    else if (k == "ratio_bin") s.ratio_bin = x;
    else if (k == "lattice_step") s.lattice_step = x;
    else if (k == "rho") s.rho = x;
    else if (k == "tolerance") s.tolerance = x;
    else if (k == "coordinate_error") s.coordinate_error = x;
    else if (k == "tolerance_class") s.tolerance_class = static_cast<int>(x);  // informative
    else throw InvalidParameter(source + ": unknown key fragile_steps." + k, "fragile_steps." + k);
  }
  const bool ok = s.rho > 0 ? s.lattice_step > 0 && std::isfinite(s.lattice_step)
                             : s.rho == 0 && s.delta_theta > 0 && s.delta_r > 0 && std::isfinite(s.delta_r);
  if (!ok || !(s.ratio_bin > 0) || !std::isfinite(s.ratio_bin) || !std::isfinite(s.rho))
    throw InvalidParameter(source + ": fragile_steps needs rho >= 0, a positive ratio_bin, and a positive lattice_step "
                                  "(rho > 0) or positive delta_theta and delta_r (rho = 0)",
                           "fragile_steps");
  return s;
}

void params_from_json(const nlohmann::json& j, WatermarkParams& p, const std::string& source) {
  if (!j.is_object()) throw InvalidParameter(source + ": parameters must be a JSON object");
  for (const auto& [k, v] : j.items()) {
    if (k == "fragile_steps") {
      try {
        p.fragile.steps = fragile_steps_from_json(v, source);
      } catch (const InvalidParameter&) {
        throw;
      } catch (const ParameterError& e) {
        throw InvalidParameter(e.what(), "fragile_steps");
      }
      continue;
    }
    const ParamSpec* spec = find_parameter(k);
    if (!spec) throw InvalidParameter(source + ": unknown parameter '" + k + "' (see docs/parameters.md)", k);
    switch (spec->type) {
      case ParamSpec::Type::kChoice:
        if (!v.is_string()) throw InvalidParameter(source + ": " + k + " must be " + parameter_range(*spec) + " (a string), not " + v.dump(), k);
        set_parameter_text(p, *spec, v.get<std::string>(), source);
        break;
      case ParamSpec::Type::kBool:
        if (!v.is_boolean()) throw InvalidParameter(source + ": " + k + " must be true or false, not " + v.dump(), k);
        set_parameter(p, *spec, v.get<bool>() ? 1 : 0, source);
        break;
      default:
        if (!v.is_number()) throw InvalidParameter(source + ": " + k + " must be " + parameter_range(*spec) + ", not " + v.dump(), k);
        set_parameter(p, *spec, v.get<double>(), source);
    }
  }
}

nlohmann::json saved_params_json(const WatermarkParams& p, const FragileSteps* steps) {
  nlohmann::json j = params_to_json(p);
  if (steps) j["fragile_steps"] = report::fragile_steps_json(*steps);
  return j;
}

void params_from_file(const std::string& path, WatermarkParams& p) {
  std::ifstream in(path);
  if (!in) throw InvalidParameter(path + ": cannot read the parameter file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidParameter(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  params_from_json(j, p, path);
}

WatermarkParams parse_params(Args& args) {
  WatermarkParams p;
  if (const auto file = args.get("params")) {
    params_from_file(*file, p);
  }
  // Every option of the table that takes a value; --soft-decoding / --hard-decoding and --paper are switches.
  for (const ParamSpec& spec : parameter_table()) {
    if (spec.flag.empty() || spec.type == ParamSpec::Type::kBool) continue;
    if (const auto v = args.get(spec.flag)) set_parameter_text(p, spec, *v, "", "--" + spec.flag);
  }
  if (args.flag("soft-decoding")) p.robust.soft = true;
  if (args.flag("hard-decoding")) p.robust.soft = false;
  if (args.flag("paper")) {
    p.robust = paper_robust_mode(p.robust);
    p.fragile.paper = true;
    p.hc.scheme = HighCapacityOptions::Scheme::kPaper;
  }
  validate_parameters(p);
  return p;
}

Keys parse_key(Args& args) {
  const auto key = args.get("key");
  const auto file = args.get("key-file");
  if (key && file) throw InvalidParameter("give either --key or --key-file, not both");
  if (key) return Keys::from_passphrase(*key);
  if (file) return Keys::from_file(*file);
  throw InvalidParameter("a key is required: --key PASSPHRASE or --key-file FILE");
}

}  // namespace hwm::cli
