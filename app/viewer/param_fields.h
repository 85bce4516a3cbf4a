// The viewer's numeric fields. A field applies what is typed when the user confirms it (Enter, Tab or a click
// elsewhere), never at a keystroke: typing "1.5" into alpha_rob used to put 1 in force on the way, and
// "1e300" put 1000. A confirmed value that is refused stays in the field, in red with the message and the
// value still in force beside it, and never reaches the settings; while any field holds a refused value,
// the viewer disables Embed and Apply and says which field is the reason.
//
// CommitFields is the field itself, for any numeric value with a check; ParamFields makes the fields of the
// library's parameter table (schemes/parameters.h), whose labels, tooltips (help, range, default) and
// checks come from the table, so nothing in the viewer evaluates a parameter the library has not accepted.
#pragma once

#include <functional>
#include <map>
#include <string>

#include "schemes/parameters.h"

namespace hwm::app {

class CommitFields {
 public:
  using Check = std::function<std::string(double)>;  // empty when accepted, else the message
  // Draws the field `label` (also its id and its name in errors()) showing *value, with - / + buttons of
  // `step` when step > 0; true when a confirmed, accepted value was written to *value.
  bool field(const std::string& label, double* value, bool integer, const Check& check, const std::string& help,
             double step = 0);
  // `text` typed and confirmed (GUI scripts' "type" action): empty when accepted and written, else the message,
  // which the field then shows.
  std::string commit(const std::string& label, const std::string& text, double* value, bool integer, const Check& check);
  // The fields that hold a refused value: label -> message.
  const std::map<std::string, std::string>& errors() const { return errors_; }
  void reset() { text_.clear(), errors_.clear(); }

 private:
  std::map<std::string, std::string> text_;  // refused text, by label
  std::map<std::string, std::string> errors_;
};

class ParamFields {
 public:
  // Draws the field of `key` (a numeric or boolean parameter); true when an accepted value changed `s`.
  bool field(const std::string& key, WatermarkParams& s, double step = 0);
  // Types `text` into the field of `key` and confirms it, as a user would (GUI scripts): the library's
  // message when refused (the field then shows it), empty when accepted and set.
  std::string type(const std::string& key, const std::string& text, WatermarkParams& s);
  // The fields that hold a refused value: key -> message.
  const std::map<std::string, std::string>& errors() const { return errors_; }
  // Forgets refused drafts (after Load or Reset of the parameters, or a new mesh).
  void reset() { fields_.reset(), errors_.clear(); }

 private:
  void sync_errors();
  CommitFields fields_;  // by the parameter's label
  std::map<std::string, std::string> errors_;  // by key
};

// "1", "0.25", "1e-05": a value as the fields show it (up to 10 significant digits).
std::string field_text(double v, bool integer);

}  // namespace hwm::app
