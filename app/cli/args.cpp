#include "cli/args.h"

#include <charconv>
#include <cmath>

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
      } else {
        if (i + 1 >= argc) throw InvalidParameter("option --" + name + " needs a value");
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

void Args::finish() const {
  for (const auto& [k, v] : values_)
    if (!used_.count(k)) throw InvalidParameter("unknown option --" + k + " (see hwm --help)");
}

}  // namespace hwm::cli
