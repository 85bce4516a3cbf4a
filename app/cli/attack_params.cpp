#include "cli/attack_params.h"

#include <charconv>
#include <cmath>
#include <functional>
#include <sstream>

#include "core/error.h"

namespace hwm::cli {

namespace {

using Getter = std::function<std::optional<std::string>(const std::string&)>;

double to_number(const std::string& name, const std::string& v) {
  double x = 0;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size() || !std::isfinite(x))
    throw InvalidParameter("--" + name + ": '" + v + "' is not a finite number");
  return x;
}

int to_int(const std::string& name, const std::string& v) {
  const double x = to_number(name, v);
  if (x != std::floor(x) || std::abs(x) > 1e9) throw InvalidParameter("--" + name + ": '" + v + "' is not an integer");
  return static_cast<int>(x);
}

Vec3 to_vec3(const std::string& name, const std::string& v) {
  Vec3 r;
  std::stringstream ss(v);
  std::string part;
  int k = 0;
  while (std::getline(ss, part, ',')) {
    if (k == 3) break;
    r[k++] = to_number(name, part);
  }
  if (k != 3 || std::getline(ss, part, ',')) throw InvalidParameter("--" + name + ": '" + v + "' is not X,Y,Z");
  return r;
}

bool to_bool(const std::string& v) { return v != "0" && v != "false"; }

AttackOptions parse(const Getter& get) {
  AttackOptions a;
  if (auto v = get("seed")) {
    const double s = to_number("seed", *v);
    // Below 2^53: every such integer is exact in the double it was read as (and a cast of 1e300 is undefined).
    if (s < 0 || s != std::floor(s) || s >= 9007199254740992.0)
      throw InvalidParameter("--seed takes a non-negative integer below 2^53, not " + *v);
    a.seed = static_cast<std::uint64_t>(s);
  }
  if (auto v = get("reorder")) a.reorder = to_bool(*v);
  if (auto v = get("similarity")) a.similarity = to_bool(*v);
  const auto axis = get("rotate-axis"), deg = get("rotate-deg"), tr = get("translate"), sc = get("scale");
  if (axis || deg || tr || sc) {
    Similarity s;
    if (axis) s.axis = to_vec3("rotate-axis", *axis);
    if (deg) s.angle_deg = to_number("rotate-deg", *deg);
    if (tr) s.translation = to_vec3("translate", *tr);
    if (sc) s.scale = to_number("scale", *sc);
    a.similarity_given = s;
  }
  if (auto v = get("noise")) a.noise = to_number("noise", *v);
  if (auto v = get("noise-kind")) {
    if (*v == "uniform") a.noise_kind = NoiseKind::kUniform;
    else if (*v == "gaussian") a.noise_kind = NoiseKind::kGaussian;
    else if (*v == "binary") a.noise_kind = NoiseKind::kBinary;
    else throw InvalidParameter("--noise-kind takes uniform, gaussian or binary, not '" + *v + "'");
  }
  if (auto v = get("smooth")) a.smooth = to_int("smooth", *v);
  if (auto v = get("lambda")) a.lambda = to_number("lambda", *v);
  if (auto v = get("quantize")) a.quantize = to_int("quantize", *v);
  if (auto v = get("quantize-mode")) {
    if (*v == "center") a.quantize_mode = QuantizeMode::kCenter;
    else if (*v == "bbox") a.quantize_mode = QuantizeMode::kBBox;
    else throw InvalidParameter("--quantize-mode takes center or bbox, not '" + *v + "'");
  }
  if (auto v = get("precision")) a.precision = to_int("precision", *v);
  if (auto v = get("local-noise")) a.local_noise = to_number("local-noise", *v);
  if (auto v = get("local-pull")) a.local_pull = to_number("local-pull", *v);
  if (auto v = get("local-rotate")) a.local_rotate = to_number("local-rotate", *v);
  if (auto v = get("center")) a.region.center = to_int("center", *v);
  if (auto v = get("radius")) a.region.radius = to_number("radius", *v);
  if (auto v = get("crop")) a.crop = to_number("crop", *v);
  if (auto v = get("simplify")) a.simplify = to_number("simplify", *v);
  if (auto v = get("cluster")) a.cluster = to_number("cluster", *v);
  if (auto v = get("quadric")) a.quadric = to_number("quadric", *v);
  if (auto v = get("subdivide")) a.subdivide = *v;
  return a;
}

}  // namespace

const std::set<std::string>& attack_flags() {
  static const std::set<std::string> f = {"reorder", "similarity"};
  return f;
}

AttackOptions parse_attack(Args& args) {
  AttackOptions a = parse([&](const std::string& n) { return args.get(n); });
  if (auto v = args.get("vertices")) {  // a file of vertex indices, whitespace separated
    std::string list = *v;
    for (char& c : list)
      if (c == ',') c = ' ';
    std::istringstream in(list);
    std::string tok;
    while (in >> tok) a.region.vertices.push_back(to_int("vertices", tok));
    if (a.region.vertices.empty()) throw InvalidParameter("--vertices takes a comma-separated list of vertex indices");
  }
  return a;
}

AttackOptions attack_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InvalidParameter(where + ": an attack must be a JSON object");
  static const std::set<std::string> known = {"seed", "reorder", "similarity", "rotate-axis", "rotate-deg", "translate",
                                              "scale", "noise", "noise-kind", "smooth", "lambda", "quantize",
                                              "quantize-mode", "precision", "local-noise", "local-pull", "local-rotate",
                                              "center", "radius", "crop", "simplify", "cluster", "quadric", "subdivide", "vertices", "name", "description"};
  for (const auto& [k, v] : j.items())
    if (!known.count(k)) throw InvalidParameter(where + ": unknown attack option \"" + k + "\"");
  try {
    AttackOptions a = parse([&](const std::string& n) -> std::optional<std::string> {
      if (!j.contains(n)) return std::nullopt;
      const auto& v = j[n];
      if (v.is_string()) return v.get<std::string>();
      if (v.is_boolean()) return std::string(v.get<bool>() ? "1" : "0");
      if (v.is_array()) {  // [x, y, z]
        std::string s;
        for (const auto& e : v) s += (s.empty() ? "" : ",") + e.dump();
        return s;
      }
      return v.dump();
    });
    if (j.contains("vertices"))
      for (const auto& v : j["vertices"]) {
        const double x = v.is_number() ? v.get<double>() : -1;  // a cast of 1e300 to int is undefined
        if (!(x >= 0 && x <= 2147483647.0 && x == std::floor(x)))
          throw InvalidParameter("vertices: " + v.dump() + " is not a vertex index");
        a.region.vertices.push_back(static_cast<int>(x));
      }
    return a;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidParameter(where + ": " + e.what());
  } catch (const ParameterError& e) {
    throw InvalidParameter(where + ": " + e.what());
  }
}

nlohmann::json attack_to_json(const AttackOptions& a) {
  nlohmann::json j;
  j["seed"] = a.seed;
  if (a.reorder) j["reorder"] = true;
  if (a.similarity) j["similarity"] = true;
  if (a.similarity_given) {
    const Similarity& s = *a.similarity_given;
    j["rotate-axis"] = {s.axis.x, s.axis.y, s.axis.z};
    j["rotate-deg"] = s.angle_deg;
    j["translate"] = {s.translation.x, s.translation.y, s.translation.z};
    j["scale"] = s.scale;
  }
  if (a.noise > 0) {
    j["noise"] = a.noise;
    j["noise-kind"] = a.noise_kind == NoiseKind::kUniform ? "uniform" : a.noise_kind == NoiseKind::kGaussian ? "gaussian" : "binary";
  }
  if (a.smooth > 0) j["smooth"] = a.smooth, j["lambda"] = a.lambda;
  if (a.quantize > 0) j["quantize"] = a.quantize, j["quantize-mode"] = a.quantize_mode == QuantizeMode::kCenter ? "center" : "bbox";
  if (a.precision > 0) j["precision"] = a.precision;
  if (a.local_noise > 0) j["local-noise"] = a.local_noise;
  if (a.local_pull != 0) j["local-pull"] = a.local_pull;
  if (a.local_rotate != 0) j["local-rotate"] = a.local_rotate;
  if (a.region.center >= 0) j["center"] = a.region.center, j["radius"] = a.region.radius;
  if (!a.region.vertices.empty()) j["vertices"] = a.region.vertices;
  if (a.crop > 0) j["crop"] = a.crop;
  if (a.simplify > 0) j["simplify"] = a.simplify;
  if (a.cluster > 0) j["cluster"] = a.cluster;
  if (a.quadric > 0) j["quadric"] = a.quadric;
  if (!a.subdivide.empty()) j["subdivide"] = a.subdivide;
  j["description"] = a.describe();
  return j;
}

}  // namespace hwm::cli
