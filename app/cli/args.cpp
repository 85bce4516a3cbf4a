#include "cli/args.h"

#include <charconv>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace hwm::cli {

Args::Args(int argc, char** argv, int first, const std::set<std::string>& flags) {
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::string name = a.substr(2), value;
      const size_t eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      } else if (flags.count(name) || name == "no-weld") {  // --no-weld: every command that reads a mesh
        value = "1";
      } else if (i + 1 >= argc || (std::string(argv[i + 1]).rfind("--", 0) == 0 && std::string(argv[i + 1]).size() > 2)) {
        missing_.insert(name);
        continue;
      } else {
        value = argv[++i];
      }
      values_[name] = value;
    } else {
      positionals_.push_back(a);
    }
  }
}

bool Args::flag(const std::string& name) {
  used_.insert(name);
  return values_.count(name) > 0 && values_[name] != "0" && values_[name] != "false";
}

std::optional<std::string> Args::get(const std::string& name) {
  used_.insert(name);
  if (missing_.count(name)) throw InvalidParameter("option --" + name + " needs a value", name);
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::get_or(const std::string& name, const std::string& fallback) {
  return get(name).value_or(fallback);
}

double Args::number(const std::string& name, double fallback) {
  const auto v = get(name);
  if (!v) return fallback;
  double x = 0;
  const auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || p != v->data() + v->size() || !std::isfinite(x))
    throw InvalidParameter("option --" + name + ": '" + *v + "' is not a finite number");
  return x;
}

int Args::integer(const std::string& name, int fallback) {
  const auto v = get(name);
  if (!v) return fallback;
  int x = 0;
  const auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || p != v->data() + v->size())
    throw InvalidParameter("option --" + name + ": '" + *v + "' is not an integer");
  return x;
}

namespace {
// Edits (insertions, deletions, substitutions, swaps of neighbours) from a to b.
size_t edits(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}
}  // namespace

void Args::finish() const {
  std::vector<std::string> given;
  for (const auto& [k, v] : values_) given.push_back(k);
  given.insert(given.end(), missing_.begin(), missing_.end());
  for (const std::string& k : given) {
    if (used_.count(k)) continue;
    std::string nearest;
    size_t best = 3;  // at most two slips
    for (const std::string& u : used_)
      if (const size_t e = edits(k, u); e < best && !values_.count(u) && !missing_.count(u)) best = e, nearest = u;
    throw InvalidParameter("unknown option --" + k +
                               (nearest.empty() ? " (see hwm --help)" : " (did you mean --" + nearest + "?)"),
                           k);
  }
}

}  // namespace hwm::cli
