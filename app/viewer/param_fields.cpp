#include "viewer/param_fields.h"
#include "viewer/widgets.h"

#include <imgui.h>

#include <cmath>
#include <limits>

namespace hwm::app {

bool ParamFields::accept(const ParamSpec& p, double v, ParameterSet& s) {
  const std::string problem = check_parameter(p, v, p.label);
  if (!problem.empty()) {
    draft_[p.key] = v;
    errors_[p.key] = problem;
    return false;
  }
  draft_.erase(p.key);
  errors_.erase(p.key);
  const bool changed = p.get(s) != v;
  p.set(s, v);
  return changed;
}

bool ParamFields::field(const std::string& key, ParameterSet& s, double step) {
  const ParamSpec* p = find_parameter(key);
  if (!p || p->type == ParamSpec::Type::kChoice) {
    ImGui::TextDisabled("(no field for %s)", key.c_str());
    return false;
  }
  const auto d = draft_.find(key);
  double v = d != draft_.end() ? d->second : p->get(s);
  bool edited = false;
  if (p->type == ParamSpec::Type::kBool) {
    bool b = v != 0;
    edited = ImGui::Checkbox(p->label.c_str(), &b);
    v = b ? 1 : 0;
  } else if (p->type == ParamSpec::Type::kInt) {
    // The field holds an int; a draft beyond int's range (from a script) is shown clamped.
    int i = static_cast<int>(std::fmax(std::fmin(v, std::numeric_limits<int>::max()), std::numeric_limits<int>::min()));
    edited = ImGui::InputInt(p->label.c_str(), &i);
    if (edited) v = i;
  } else {
    edited = ImGui::InputDouble(p->label.c_str(), &v, step, step * 10, "%.6g");
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("%s\n%s: %s, default %s%s", p->help.c_str(), p->key.c_str(), parameter_range(*p).c_str(),
                      parameter_default(*p).c_str(), p->unit.empty() ? "" : (" " + p->unit).c_str());
  const bool changed = edited && accept(*p, v, s);
  const auto e = errors_.find(key);
  if (e != errors_.end()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.35f, 1));
    wrappedf("%s", e->second.c_str());
    ImGui::PopStyleColor();
  }
  return changed;
}

std::string ParamFields::type(const std::string& key, const std::string& text, ParameterSet& s) {
  const ParamSpec* p = find_parameter(key);
  if (!p) throw InvalidParameter("no parameter field \"" + key + "\" (see docs/parameters.md)");
  if (p->type == ParamSpec::Type::kChoice) {
    ParameterSet copy = s;
    try {
      set_parameter_text(copy, *p, text, "", p->label);
    } catch (const ParameterError& e) {
      return e.what();
    }
    s = copy;
    return "";
  }
  double v = std::nan("");
  try {
    ParameterSet probe;
    set_parameter_text(probe, *p, text, "", p->label);  // parses; a value out of range throws below
    v = p->get(probe);
  } catch (const ParameterError&) {
    // Not accepted as typed: keep it as the draft when it is a number, so the field shows it.
    char* end = nullptr;
    v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end) {
      errors_[key] = p->label + " must be " + parameter_range(*p) + ", not '" + text + "'";
      return errors_[key];
    }
  }
  accept(*p, v, s);
  const auto e = errors_.find(key);
  return e == errors_.end() ? "" : e->second;
}

}  // namespace hwm::app
