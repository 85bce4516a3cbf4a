#include "cli/params.h"

#include <cmath>
#include <fstream>
#include <set>

#include "core/error.h"

namespace hwm::cli {

nlohmann::json params_to_json(const CliParams& p) {
  const WatermarkParams& w = p.wm;
  return {{"epsilon_rob", w.robust.epsilon},      {"alpha_rob", w.robust.alpha},
          {"robust_max_edges", w.robust.max_edges}, {"robust_bits", p.robust_bits},
          {"hc_level", w.hc.level},               {"G", w.hc.group},
          {"epsilon_hc", w.hc.epsilon},           {"alpha_hc", w.hc.alpha},
          {"M", w.fragile.symbols},               {"delta_theta", w.fragile.delta_theta},
          {"delta_r", w.fragile.delta_r},         {"alpha_theta", w.fragile.alpha_theta},
          {"alpha_r", w.fragile.alpha_r},         {"fragile_tolerance", w.fragile.tolerance},
          {"max_levels", w.max_levels},           {"precision", w.precision},
          {"sync", sync_name(w.robust.sync)},     {"ecc", ecc_name(w.robust.ecc)},
          {"soft", w.robust.soft},                {"seed_candidates", w.robust.seed_candidates},
          {"primitive", primitive_name(w.robust.primitive)}, {"rings", w.robust.rings},
          {"unsmooth", w.robust.unsmooth},        {"unsmooth_lambda", w.robust.unsmooth_lambda},
          {"fragile_storage", storage_name(w.fragile.storage)}, {"fragile_paper", w.fragile.paper}};
}

nlohmann::json fragile_steps_to_json(const FragileSteps& s) {
  return {{"delta_theta", s.delta_theta}, {"delta_r", s.delta_r}, {"lattice_step", s.lattice_step},
          {"ratio_bin", s.ratio_bin}, {"rho", s.rho},
          {"tolerance", s.tolerance}, {"coordinate_error", s.coordinate_error}, {"storage", s.storage}};
}

FragileSteps fragile_steps_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw ParameterError(source + ": fragile_steps must be an object");
  FragileSteps s;
  for (const auto& [k, v] : j.items()) {
    if (k == "storage") {
      if (!v.is_string()) throw ParameterError(source + ": fragile_steps.storage must be a string");
      s.storage = v.get<std::string>();
      continue;
    }
    if (!v.is_number()) throw ParameterError(source + ": fragile_steps." + k + " must be a number");
    const double x = v.get<double>();
    if (k == "delta_theta") s.delta_theta = x;
    else if (k == "delta_r") s.delta_r = x;
    else if (k == "ratio_bin") s.ratio_bin = x;
    else if (k == "lattice_step") s.lattice_step = x;
    else if (k == "rho") s.rho = x;
    else if (k == "tolerance") s.tolerance = x;
    else if (k == "coordinate_error") s.coordinate_error = x;
    else throw ParameterError(source + ": unknown key fragile_steps." + k);
  }
  const bool ok = s.rho > 0 ? s.lattice_step > 0 && std::isfinite(s.lattice_step)
                             : s.rho == 0 && s.delta_theta > 0 && s.delta_r > 0 && std::isfinite(s.delta_r);
  if (!ok || !(s.ratio_bin > 0) || !std::isfinite(s.ratio_bin) || !std::isfinite(s.rho))
    throw ParameterError(source + ": fragile_steps needs rho >= 0, a positive ratio_bin, and a positive lattice_step "
                                  "(rho > 0) or positive delta_theta and delta_r (rho = 0)");
  return s;
}

namespace {
RobustOptions::Sync parse_sync(const std::string& v, const std::string& where) {
  if (v == "length") return RobustOptions::Sync::kLength;
  if (v == "topology") return RobustOptions::Sync::kTopology;
  throw ParameterError(where + ": sync takes length or topology, not '" + v + "'");
}
RobustOptions::Ecc parse_ecc(const std::string& v, const std::string& where) {
  if (v == "none") return RobustOptions::Ecc::kNone;
  if (v == "check") return RobustOptions::Ecc::kCheck;
  if (v == "conv" || v == "viterbi") return RobustOptions::Ecc::kConv;
  if (v == "auto") return RobustOptions::Ecc::kAuto;
  throw ParameterError(where + ": ecc takes auto, none, check or conv, not '" + v + "'");
}
RobustOptions::Primitive parse_primitive(const std::string& v, const std::string& where) {
  if (v == "norm") return RobustOptions::Primitive::kNorm;
  if (v == "smoothed") return RobustOptions::Primitive::kSmoothed;
  throw ParameterError(where + ": primitive takes norm or smoothed, not '" + v + "'");
}
}  // namespace

void params_from_json(const nlohmann::json& j, CliParams& p, const std::string& source) {
  if (!j.is_object()) throw ParameterError(source + ": parameters must be a JSON object");
  WatermarkParams& w = p.wm;
  for (const auto& [k, v] : j.items()) {
    if (k == "sync" || k == "ecc" || k == "primitive") {
      if (!v.is_string()) throw ParameterError(source + ": parameter '" + k + "' must be a string");
      if (k == "sync") w.robust.sync = parse_sync(v.get<std::string>(), source);
      else if (k == "ecc") w.robust.ecc = parse_ecc(v.get<std::string>(), source);
      else w.robust.primitive = parse_primitive(v.get<std::string>(), source);
      continue;
    }
    if (k == "fragile_storage") {
      if (!v.is_string()) throw ParameterError(source + ": parameter 'fragile_storage' must be a string");
      w.fragile.storage = parse_storage(v.get<std::string>(), source + ": fragile_storage");
      continue;
    }
    if (k == "fragile_steps") {
      w.fragile.steps = fragile_steps_from_json(v, source);
      continue;
    }
    if (k == "fragile_paper") {
      if (!v.is_boolean()) throw ParameterError(source + ": parameter 'fragile_paper' must be true or false");
      w.fragile.paper = v.get<bool>();
      continue;
    }
    if (k == "soft") {
      if (!v.is_boolean()) throw ParameterError(source + ": parameter 'soft' must be true or false");
      w.robust.soft = v.get<bool>();
      continue;
    }
    if (!v.is_number()) throw ParameterError(source + ": parameter '" + k + "' must be a number");
    const double x = v.get<double>();
    // Integer parameters: a whole number an int can hold (a cast of 5.6e41 is undefined; found by fuzzing).
    static const std::set<std::string> integers{"robust_max_edges", "robust_bits", "hc_level", "G", "M", "max_levels",
                                                "seed_candidates", "rings", "unsmooth", "precision"};
    if (integers.count(k) && !(x == std::floor(x) && x >= -2147483648.0 && x <= 2147483647.0))
      throw ParameterError(source + ": parameter '" + k + "' must be an integer, not " + v.dump());
    if (k == "epsilon_rob") w.robust.epsilon = x;
    else if (k == "alpha_rob") w.robust.alpha = x;
    else if (k == "robust_max_edges") w.robust.max_edges = static_cast<int>(x);
    else if (k == "robust_bits") p.robust_bits = static_cast<int>(x);
    else if (k == "hc_level") w.hc.level = static_cast<int>(x);
    else if (k == "G") w.hc.group = static_cast<int>(x);
    else if (k == "epsilon_hc") w.hc.epsilon = x;
    else if (k == "alpha_hc") w.hc.alpha = x;
    else if (k == "M") w.fragile.symbols = static_cast<int>(x);
    else if (k == "delta_theta") w.fragile.delta_theta = x;
    else if (k == "delta_r") w.fragile.delta_r = x;
    else if (k == "alpha_theta") w.fragile.alpha_theta = x;
    else if (k == "alpha_r") w.fragile.alpha_r = x;
    else if (k == "fragile_tolerance") w.fragile.tolerance = x;
    else if (k == "max_levels") w.max_levels = static_cast<int>(x);
    else if (k == "seed_candidates") w.robust.seed_candidates = static_cast<int>(x);
    else if (k == "rings") w.robust.rings = static_cast<int>(x);
    else if (k == "unsmooth") w.robust.unsmooth = static_cast<int>(x);
    else if (k == "unsmooth_lambda") w.robust.unsmooth_lambda = x;
    else if (k == "precision") w.precision = static_cast<int>(x);
    else throw ParameterError(source + ": unknown parameter '" + k + "' (see docs/parameters.md)");
  }
}

CliParams parse_params(Args& args) {
  CliParams p;
  if (const auto file = args.get("params")) {
    std::ifstream in(*file);
    if (!in) throw ParameterError(*file + ": cannot read the parameter file");
    nlohmann::json j;
    try {
      in >> j;
    } catch (const nlohmann::json::exception& e) {
      throw ParameterError(*file + ": not valid JSON (" + std::string(e.what()) + ")");
    }
    params_from_json(j, p, *file);
  }
  WatermarkParams& w = p.wm;
  w.robust.epsilon = args.number("epsilon-rob", w.robust.epsilon);
  w.robust.alpha = args.number("alpha-rob", w.robust.alpha);
  w.robust.max_edges = args.integer("robust-max-edges", w.robust.max_edges);
  if (w.robust.max_edges < 0) throw ParameterError("--robust-max-edges must be 0 (all edges) or a positive number of edges");
  p.robust_bits = args.integer("robust-bits", p.robust_bits);
  w.hc.level = args.integer("hc-level", w.hc.level);
  w.hc.group = args.integer("G", w.hc.group);
  if (w.hc.group < 2 || w.hc.group > 100000) throw ParameterError("--G must be between 2 and 100000");
  w.hc.epsilon = args.number("epsilon-hc", w.hc.epsilon);
  w.hc.alpha = args.number("alpha-hc", w.hc.alpha);
  w.fragile.symbols = args.integer("M", w.fragile.symbols);
  w.fragile.delta_theta = args.number("delta-theta", w.fragile.delta_theta);
  w.fragile.delta_r = args.number("delta-r", w.fragile.delta_r);
  w.fragile.alpha_theta = args.number("alpha-theta", w.fragile.alpha_theta);
  w.fragile.alpha_r = args.number("alpha-r", w.fragile.alpha_r);
  w.fragile.tolerance = args.number("fragile-tolerance", w.fragile.tolerance);
  if (!(w.fragile.tolerance >= 0) || !std::isfinite(w.fragile.tolerance))
    throw ParameterError("--fragile-tolerance must be 0 (from --storage) or a positive distance in mesh units");
  if (auto v = args.get("storage")) w.fragile.storage = parse_storage(*v, "--storage");
  w.max_levels = args.integer("max-levels", w.max_levels);
  if (auto v = args.get("sync")) w.robust.sync = parse_sync(*v, "--sync");
  if (auto v = args.get("ecc")) w.robust.ecc = parse_ecc(*v, "--ecc");
  if (auto v = args.get("robust-primitive")) w.robust.primitive = parse_primitive(*v, "--robust-primitive");
  w.robust.rings = args.integer("robust-rings", w.robust.rings);
  if (w.robust.rings < -1) throw ParameterError("--robust-rings must be -1 (automatic) or at least 0");
  if (args.flag("soft-decoding")) w.robust.soft = true;
  if (args.flag("hard-decoding")) w.robust.soft = false;
  if (args.flag("paper")) {
    w.robust = paper_robust_mode(w.robust);
    w.fragile.paper = true;
  }
  w.robust.unsmooth = args.integer("unsmooth", w.robust.unsmooth);
  if (w.robust.unsmooth < 0) throw ParameterError("--unsmooth must be 0 (off) or a number of iterations");
  w.robust.unsmooth_lambda = args.number("unsmooth-lambda", w.robust.unsmooth_lambda);
  if (!(w.robust.unsmooth_lambda > 0 && w.robust.unsmooth_lambda < 0.5))
    throw ParameterError("--unsmooth-lambda must be between 0 and 0.5 (exclusive)");
  w.robust.seed_candidates = args.integer("seed-candidates", w.robust.seed_candidates);
  if (w.robust.seed_candidates < 1) throw ParameterError("--seed-candidates must be at least 1");
  w.precision = args.integer("precision", w.precision);
  if (w.precision < 0 || w.precision > 17) throw ParameterError("--precision must be between 1 and 17");
  return p;
}

Keys parse_key(Args& args) {
  const auto key = args.get("key");
  const auto file = args.get("key-file");
  if (key && file) throw ParameterError("give either --key or --key-file, not both");
  if (key) return Keys::from_passphrase(*key);
  if (file) return Keys::from_file(*file);
  throw ParameterError("a key is required: --key PASSPHRASE or --key-file FILE");
}

}  // namespace hwm::cli
