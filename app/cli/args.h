// Minimal command-line parsing for the hwm subcommands: positionals, --flag, --option VALUE and
// --option=VALUE, with every unknown or unused option reported as an error (InvalidParameter, exit 2).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace hwm::cli {

class Args {
 public:
  // `flags` are options that take no value; every other --option takes one.
  Args(int argc, char** argv, int first, const std::set<std::string>& flags);

  const std::vector<std::string>& positionals() const { return positionals_; }
  bool flag(const std::string& name);
  std::optional<std::string> get(const std::string& name);
  std::string get_or(const std::string& name, const std::string& fallback);
  double number(const std::string& name, double fallback);
  int integer(const std::string& name, int fallback);
  bool has(const std::string& name) const { return values_.count(name) > 0 || missing_.count(name) > 0; }
  // Throws InvalidParameter naming any option that was given but never read (with the nearest option the
  // command knows, when one is a typing slip away).
  void finish() const;

 private:
  std::vector<std::string> positionals_;
  std::map<std::string, std::string> values_;
  // Options given without a value (last on the line, or followed by another --option): a typo of a flag is
  // then reported as an unknown option, and a value option read without its value as needing one.
  std::set<std::string> missing_;
  mutable std::set<std::string> used_;
};

}  // namespace hwm::cli
