// The viewer's fields for the parameters of the library's table (schemes/parameters.h): the label, the
// tooltip (help, range, default) and the check come from the table. A value the table refuses stays in the
// field, with the library's message beside it, and never reaches the settings, so nothing in the viewer ever
// evaluates a parameter the library has not accepted (typing 0 into G used to kill the viewer).
#pragma once

#include <map>
#include <string>

#include "schemes/parameters.h"

namespace hwm::app {

class ParamFields {
 public:
  // Draws the field of `key` (a numeric or boolean parameter); true when an accepted value changed `s`.
  bool field(const std::string& key, ParameterSet& s, double step = 0);
  // Types `text` into the field of `key` as a user would (GUI scripts): the library's message when refused
  // (the field then shows it), empty when accepted and set.
  std::string type(const std::string& key, const std::string& text, ParameterSet& s);
  // The fields that hold a refused value: key -> message.
  const std::map<std::string, std::string>& errors() const { return errors_; }
  // Forgets refused drafts (after Load or Reset of the parameters, or a new mesh).
  void reset() { draft_.clear(), errors_.clear(); }

 private:
  bool accept(const ParamSpec& p, double v, ParameterSet& s);
  std::map<std::string, double> draft_;
  std::map<std::string, std::string> errors_;
};

}  // namespace hwm::app
