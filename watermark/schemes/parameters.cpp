#include "schemes/parameters.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hwm {

namespace {

using Type = ParamSpec::Type;

// Shortest text that reads back as the same double (19, 0.004, 1e+06), so a copied command is exact.
std::string number_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// Accessors of a numeric member of WatermarkParams.
#define HWM_NUM(field)                                                      \
  [](const WatermarkParams& s) { return static_cast<double>(s.field); },       \
      [](WatermarkParams& s, double v) { s.field = static_cast<decltype(s.field)>(v); }
#define HWM_BOOL(field)                                                     \
  [](const WatermarkParams& s) { return s.field ? 1.0 : 0.0; }, [](WatermarkParams& s, double v) { s.field = v != 0; }

ParamSpec real(std::string key, std::string flag, std::string symbol, std::string label, double lo, bool lo_open,
               double hi, bool hi_open, std::string unit, std::string help,
               std::function<double(const WatermarkParams&)> get, std::function<void(WatermarkParams&, double)> set) {
  ParamSpec p;
  p.key = std::move(key), p.flag = std::move(flag), p.symbol = std::move(symbol), p.label = std::move(label);
  p.type = Type::kReal, p.lo = lo, p.lo_open = lo_open, p.hi = hi, p.hi_open = hi_open;
  p.unit = std::move(unit), p.help = std::move(help), p.get = std::move(get), p.set = std::move(set);
  return p;
}

ParamSpec integer(std::string key, std::string flag, std::string symbol, std::string label, int lo, int hi,
                  std::optional<double> special, std::string special_meaning, std::string help,
                  std::function<double(const WatermarkParams&)> get, std::function<void(WatermarkParams&, double)> set) {
  ParamSpec p = real(std::move(key), std::move(flag), std::move(symbol), std::move(label), lo, false, hi, false, "",
                     std::move(help), std::move(get), std::move(set));
  p.type = Type::kInt;
  p.special = special;
  p.special_meaning = std::move(special_meaning);
  return p;
}

ParamSpec boolean(std::string key, std::string flag, std::string label, std::string help,
                  std::function<double(const WatermarkParams&)> get, std::function<void(WatermarkParams&, double)> set) {
  ParamSpec p = real(std::move(key), std::move(flag), "-", std::move(label), 0, false, 1, false, "", std::move(help),
                     std::move(get), std::move(set));
  p.type = Type::kBool;
  return p;
}

ParamSpec choice(std::string key, std::string flag, std::string label, std::vector<std::string> choices,
                 std::string help, std::function<std::string(const WatermarkParams&)> get,
                 std::function<void(WatermarkParams&, const std::string&, const std::string&)> set) {
  ParamSpec p;
  p.key = std::move(key), p.flag = std::move(flag), p.symbol = "-", p.label = std::move(label);
  p.type = Type::kChoice, p.choices = std::move(choices), p.help = std::move(help);
  p.get_text = std::move(get), p.set_text = std::move(set);
  return p;
}

std::string choice_list(const ParamSpec& p) {
  std::string list;
  for (size_t i = 0; i < p.choices.size(); ++i) list += (i ? (i + 1 == p.choices.size() ? " or " : ", ") : "") + p.choices[i];
  return list;
}

// A choice's setter refusing `value`; `where` is the place and the name ("FILE: --sync").
[[noreturn]] void refuse_choice(const ParamSpec& p, const std::string& value, const std::string& where) {
  throw InvalidParameter(where + " takes " + choice_list(p) + ", not '" + value + "'", p.key);
}

std::vector<ParamSpec> make_table() {
  using E = RobustOptions::Ecc;
  std::vector<ParamSpec> t;
  // Robust mark (Section IV).
  t.push_back(real("epsilon_rob", "epsilon-rob", "epsilon_rob", "epsilon_rob", 0, true, 1e6, false, "",
                   "Delta_rob = l_av / epsilon_rob (Algorithm 1 step 3)", HWM_NUM(robust.epsilon)));
  t.push_back(real("alpha_rob", "alpha-rob", "alpha_rob", "alpha_rob", 0, true, 1, false, "",
                   "compensation factor of the scalar Costa quantisation, eq. (2); 0.5 gives perfect security",
                   HWM_NUM(robust.alpha)));
  t.push_back(integer("robust_max_edges", "robust-max-edges", "-", "edge cap", 1, 100000000, 0, "all edges",
                      "use only this many of the longest coarsest edges (the paper used 64 on Feline)",
                      HWM_NUM(robust.max_edges)));
  t.push_back(integer("robust_bits", "robust-bits", "R", "payload bits", 1, 512, std::nullopt, "",
                      "extraction reads this many robust payload bits as they were embedded, without the frame (the "
                      "paper's scheme, or outputs of hwm before the frame); not given, the frame says the length "
                      "(embedding takes the payload's own length)",
                      HWM_NUM(robust_bits)));
  t.push_back(choice("sync", "sync", "sync", {"length", "topology"},
                     "robust synchronisation: edges by descending length (the paper) or by a traversal of the coarse "
                     "mesh from a seed edge (docs/robust_sync.md)",
                     [](const WatermarkParams& s) { return std::string(sync_name(s.robust.sync)); },
                     [](WatermarkParams& s, const std::string& v, const std::string& where) {
                       if (v == "length") s.robust.sync = RobustOptions::Sync::kLength;
                       else if (v == "topology") s.robust.sync = RobustOptions::Sync::kTopology;
                       else refuse_choice(*find_parameter("sync"), v, where);
                     }));
  t.push_back(choice("ecc", "ecc", "code", {"auto", "none", "check", "conv"},
                     "the robust payload's 40-bit keyed check and convolutional code (auto: the code where its copies "
                     "fit, punctured to rate 2/3 where rate 1/2 does not; docs/robust_sync.md)",
                     [](const WatermarkParams& s) { return std::string(ecc_name(s.robust.ecc)); },
                     [](WatermarkParams& s, const std::string& v, const std::string& where) {
                       if (v == "none") s.robust.ecc = E::kNone;
                       else if (v == "check") s.robust.ecc = E::kCheck;
                       else if (v == "conv" || v == "viterbi") s.robust.ecc = E::kConv;
                       else if (v == "auto") s.robust.ecc = E::kAuto;
                       else refuse_choice(*find_parameter("ecc"), v, where);
                     }));
  t.push_back(boolean("soft", "soft-decoding", "soft decoding",
                      "combine the repetitions by signed distances to the decision boundary (true) or by the paper's "
                      "majority vote (false, --hard-decoding)",
                      HWM_BOOL(robust.soft)));
  t.push_back(integer("seed_candidates", "seed-candidates", "-", "seed candidates", 1, 8, std::nullopt, "",
                      "topology sync: the longest edges tried as seeds at extraction, both directions each",
                      HWM_NUM(robust.seed_candidates)));
  t.push_back(choice("primitive", "robust-primitive", "primitive", {"norm", "smoothed"},
                     "what the robust mark quantises: the WCV norm (the paper) or the norm of the WCV between ring "
                     "means of the dense mesh (docs/robust_sync.md)",
                     [](const WatermarkParams& s) { return std::string(primitive_name(s.robust.primitive)); },
                     [](WatermarkParams& s, const std::string& v, const std::string& where) {
                       if (v == "norm") s.robust.primitive = RobustOptions::Primitive::kNorm;
                       else if (v == "smoothed") s.robust.primitive = RobustOptions::Primitive::kSmoothed;
                       else refuse_choice(*find_parameter("primitive"), v, where);
                     }));
  t.push_back(integer("rings", "robust-rings", "-", "rings", 0, 64, -1,
                      "automatic: 3/8 of 2^(J-1) for J >= 4, else 0",
                      "smoothed primitive: rings of the means (0: the norm)", HWM_NUM(robust.rings)));
  t.push_back(integer("unsmooth", "unsmooth", "-", "undo smoothing", 1, 60, 0, "off",
                      "extraction: when a coded payload does not verify, retry with 1 .. N Laplacian smoothing "
                      "iterations undone (at most 60, so that the false-positive bound stays below 1e-9)",
                      HWM_NUM(robust.unsmooth)));
  t.push_back(real("unsmooth_lambda", "unsmooth-lambda", "-", "undo lambda", 0, true, 0.5, true, "",
                   "the lambda of the undone smoothing iterations", HWM_NUM(robust.unsmooth_lambda)));
  // High-capacity mark (Section V; the coded scheme, docs/high_capacity.md).
  t.push_back(choice("hc_scheme", "hc-scheme", "scheme", {"coded", "paper"},
                     "coded: topology-synchronised dither modulation under a Reed-Solomon code, which survives noise and "
                     "quantisation (docs/high_capacity.md); paper: Section V's permutation code (--paper)",
                     [](const WatermarkParams& s) { return std::string(hc_scheme_name(s.hc.scheme)); },
                     [](WatermarkParams& s, const std::string& v, const std::string& where) {
                       if (v == "coded") s.hc.scheme = HighCapacityOptions::Scheme::kCoded;
                       else if (v == "paper") s.hc.scheme = HighCapacityOptions::Scheme::kPaper;
                       else refuse_choice(*find_parameter("hc_scheme"), v, where);
                     }));
  t.push_back(integer("hc_level", "hc-level", "H", "level H", 2, 30, -1, "2 (coded), J - 1 (paper)",
                      "the level of the high-capacity mark, 1 < H < J (Algorithm 2)", HWM_NUM(hc.level)));
  t.push_back(real("hc_step", "hc-step", "-", "hc step", 0, true, 0.02, false, "",
                   "coded scheme: the largest modulation step the embedder may take, over the mean centroid distance "
                   "of level H (it takes the smallest that meets the robustness; the extractor needs none); each WCV "
                   "moves at most half a step along its edge", HWM_NUM(hc.step)));
  t.push_back(integer("hc_robustness", "hc-robustness", "-", "hc robustness", 6, 24, 0,
                      "automatic: 12 bits where the payload can have it, else the largest step",
                      "coded scheme: the bbox quantisation depth (bits) the payload must survive by the noise model, "
                      "with the smallest step that does it; fewer bits, less capacity (hwm info shows the trade-off)",
                      HWM_NUM(hc.robustness)));
  t.push_back(integer("G", "G", "G", "G", 2, 100000, std::nullopt, "",
                      "the paper's scheme: edges per group, floor(log2 G!) bits per group, eq. (3)", HWM_NUM(hc.group)));
  t.push_back(real("epsilon_hc", "epsilon-hc", "epsilon_hc", "epsilon_hc", 0, true, 1e6, false, "",
                   "the paper's scheme: p = l_av / epsilon_hc, the residue modulus (Section V-A)", HWM_NUM(hc.epsilon)));
  t.push_back(real("alpha_hc", "alpha-hc", "-", "alpha_hc", 0, true, 1, false, "",
                   "the paper's scheme: compensation of the residue (Algorithm 2 step 9); below 1 the slots shrink",
                   HWM_NUM(hc.alpha)));
  // Fragile mark (Section VI).
  t.push_back(integer("M", "M", "M", "M", 2, 4096, std::nullopt, "",
                      "the number of legal symbols of the M-symbol scalar Costa scheme, eqs. (4)-(6)",
                      HWM_NUM(fragile.symbols)));
  t.push_back(real("delta_theta", "delta-theta", "Delta_theta", "Delta_theta", 0, true, 90.0 * 4096, false, "degrees",
                   "quantisation step of the angle theta, eq. (4), at most 90 M (the paper's scheme)",
                   HWM_NUM(fragile.delta_theta)));
  t.push_back(real("delta_r", "delta-r", "Delta_r", "Delta_r", 0, true, 1e6, false, "",
                   "quantisation step of the norm ratio r = |c| / |e|, eq. (6) (the paper's scheme)",
                   HWM_NUM(fragile.delta_r)));
  t.push_back(real("alpha_theta", "alpha-theta", "alpha_theta", "alpha_theta", 0, true, 1, false, "",
                   "compensation of the symbol-preserving angle quantisation, eq. (5)", HWM_NUM(fragile.alpha_theta)));
  t.push_back(real("alpha_r", "alpha-r", "alpha_r", "alpha_r", 0, true, 1, false, "",
                   "compensation of the constrained ratio quantisation (Section VI-A)", HWM_NUM(fragile.alpha_r)));
  {
    ParamSpec p = real("fragile_tolerance", "fragile-tolerance", "Dis", "tolerance", 0, true, 1e12, false, "mesh units",
                       "the vertex move the fragile mark must survive; replaces the storage's bound (docs/fragile.md)",
                       HWM_NUM(fragile.tolerance));
    p.special = 0;
    p.special_meaning = "from the storage";
    t.push_back(p);
  }
  t.push_back(choice("fragile_storage", "storage", "storage", {"default", "exact", "float32", "digits:N", "decimals:N"},
                     "what the fragile mark must survive untouched: default (float32, 7 significant digits, 6 decimals "
                     "in the unit sphere), exact (nothing: the paper's steps), float32, digits:N, decimals:N",
                     [](const WatermarkParams& s) { return storage_name(s.fragile.storage); },
                     [](WatermarkParams& s, const std::string& v, const std::string& where) {
                       try {
                         s.fragile.storage = parse_storage(v, where);
                       } catch (const ParameterError& e) {
                         if (v.rfind("digits:", 0) == 0 || v.rfind("decimals:", 0) == 0)
                           throw InvalidParameter(e.what(), "fragile_storage");
                         refuse_choice(*find_parameter("fragile_storage"), v, where);
                       }
                     }));
  t.push_back(boolean("fragile_paper", "", "paper's fragile scheme",
                      "the paper's theta / r quantisation with Delta_theta and Delta_r as given and nothing tolerated "
                      "(the command line's --paper)",
                      HWM_BOOL(fragile.paper)));
  // The framework.
  t.push_back(integer("max_levels", "max-levels", "J", "max levels", 1, 30, -1, "all levels",
                      "analysis depth; the robust mark lives at level J", HWM_NUM(max_levels)));
  t.push_back(integer("precision", "precision", "-", "precision", 1, 17, 0, "exact",
                      "significant digits of the output file; the points are chosen on that grid",
                      HWM_NUM(precision)));
  return t;
}

#undef HWM_NUM
#undef HWM_BOOL

std::string display_name(const ParamSpec& p, const std::string& name) { return name.empty() ? p.key : name; }

}  // namespace

const std::vector<ParamSpec>& parameter_table() {
  static const std::vector<ParamSpec> table = make_table();
  return table;
}

const ParamSpec* find_parameter(const std::string& key) {
  for (const ParamSpec& p : parameter_table())
    if (p.key == key) return &p;
  return nullptr;
}

const ParamSpec* find_parameter_flag(const std::string& flag) {
  for (const ParamSpec& p : parameter_table())
    if (!p.flag.empty() && p.flag == flag) return &p;
  return nullptr;
}

std::string parameter_range(const ParamSpec& p) {
  switch (p.type) {
    case Type::kBool: return "true or false";
    case Type::kChoice: return choice_list(p);
    case Type::kInt: {
      std::string s = "an integer from " + number_text(p.lo) + " to " + number_text(p.hi);
      if (p.special) s = number_text(*p.special) + " (" + p.special_meaning + ") or " + s;
      return s;
    }
    case Type::kReal: {
      std::string s = std::string("a number in ") + (p.lo_open ? "(" : "[") + number_text(p.lo) + ", " +
                      number_text(p.hi) + (p.hi_open ? ")" : "]");
      if (p.special) s = number_text(*p.special) + " (" + p.special_meaning + ") or " + s;
      return s;
    }
  }
  return "";
}

std::string parameter_default(const ParamSpec& p) { return parameter_text(WatermarkParams{}, p); }

std::string parameter_text(const WatermarkParams& s, const ParamSpec& p) {
  if (p.type == Type::kChoice) return p.get_text(s);
  if (p.type == Type::kBool) return p.get(s) != 0 ? "true" : "false";
  return number_text(p.get(s));
}

std::string check_parameter(const ParamSpec& p, double v, const std::string& name) {
  if (p.type == Type::kChoice) return "";
  if (p.special && v == *p.special) return "";
  bool ok = std::isfinite(v);
  if (ok && (p.type == Type::kInt || p.type == Type::kBool)) ok = v == std::floor(v);
  if (ok) ok = (p.lo_open ? v > p.lo : v >= p.lo) && (p.hi_open ? v < p.hi : v <= p.hi);
  if (ok) return "";
  return display_name(p, name) + " must be " + parameter_range(p) + ", not " + number_text(v);
}

void set_parameter(WatermarkParams& s, const ParamSpec& p, double v, const std::string& where, const std::string& name) {
  const std::string prefix = where.empty() ? "" : where + ": ";
  if (p.type == Type::kChoice) throw InvalidParameter(prefix + display_name(p, name) + " takes " + parameter_range(p), p.key);
  const std::string problem = check_parameter(p, v, name);
  if (!problem.empty()) throw InvalidParameter(prefix + problem, p.key);
  p.set(s, v);
}

void set_parameter_text(WatermarkParams& s, const ParamSpec& p, const std::string& text, const std::string& where,
                        const std::string& name) {
  const std::string prefix = where.empty() ? "" : where + ": ";
  const std::string n = display_name(p, name);
  if (p.type == Type::kChoice) return p.set_text(s, text, prefix + n);
  if (p.type == Type::kBool) {
    if (text == "true" || text == "1") return p.set(s, 1);
    if (text == "false" || text == "0") return p.set(s, 0);
    throw InvalidParameter(prefix + n + " must be true or false, not '" + text + "'", p.key);
  }
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty())
    throw InvalidParameter(prefix + n + " must be " + parameter_range(p) + ", not '" + text + "'", p.key);
  set_parameter(s, p, v, where, name);
}

std::vector<std::pair<std::string, std::string>> parameter_problems(const WatermarkParams& s) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const ParamSpec& p : parameter_table()) {
    if (p.type == Type::kChoice) continue;  // an enum or a parsed storage cannot hold a value out of range
    const std::string problem = check_parameter(p, p.get(s));
    if (!problem.empty()) out.emplace_back(p.key, problem);
  }
  return out;
}

void validate_parameters(const WatermarkParams& s, const std::string& where) {
  const auto problems = parameter_problems(s);
  if (!problems.empty())
    throw InvalidParameter(where.empty() ? problems[0].second : where + ": " + problems[0].second, problems[0].first);
}

static std::string escaped(const std::string& s) {  // a | inside a Markdown table cell
  std::string o;
  for (char c : s) o += c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

std::string parameters_markdown() {
  std::ostringstream o;
  o << "| option | JSON (`--params`, batch `params`, GUI script) | paper | range | default | unit | meaning |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const ParamSpec& p : parameter_table()) {
    std::string flag = p.flag.empty() ? "-" : "`--" + p.flag + "`";
    if (p.key == "soft") flag = "`--soft-decoding`, `--hard-decoding`";
    if (p.key == "fragile_paper") flag = "`--paper` (fragile part)";
    o << "| " << flag << " | `" << p.key << "` | " << p.symbol << " | " << parameter_range(p) << " | "
      << parameter_default(p) << " | " << (p.unit.empty() ? "-" : p.unit) << " | " << escaped(p.help) << " |\n";
  }
  return o.str();
}

}  // namespace hwm
