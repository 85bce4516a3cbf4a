#include "viewer/param_fields.h"
#include "viewer/widgets.h"

#include <imgui.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hwm::app {

std::string field_text(double v, bool integer) {
  char buf[64];
  if (integer && std::fabs(v) < 1e15) std::snprintf(buf, sizeof buf, "%.0f", v);
  else std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string CommitFields::commit(const std::string& label, const std::string& text, double* value, bool integer,
                                 const Check& check) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  std::string problem;
  while (end && *end == ' ') ++end;
  const bool hex = text.find_first_of("xXpP") != std::string::npos;  // strtod would read "0x10" as 16
  if (text.empty() || end == text.c_str() || *end || hex) problem = label + " must be a number, not '" + text + "'";
  else if (integer && std::isfinite(v) && v != std::floor(v)) problem = label + " must be an integer, not " + text;
  else problem = check(v);
  if (!problem.empty()) {
    text_[label] = text;
    errors_[label] = problem;
    return problem;
  }
  text_.erase(label);
  errors_.erase(label);
  *value = v;
  return "";
}

bool CommitFields::field(const std::string& label, double* value, bool integer, const Check& check,
                         const std::string& help, double step) {
  ImGui::PushID(label.c_str());
  const auto refused = text_.find(label);
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s", refused != text_.end() ? refused->second.c_str() : field_text(*value, integer).c_str());
  const float buttons = step > 0 ? 2 * (ImGui::GetFrameHeight() + ImGui::GetStyle().ItemInnerSpacing.x) : 0;
  ImGui::SetNextItemWidth(std::max(40.0f, ImGui::CalcItemWidth() - buttons));
  const bool refused_now = refused != text_.end();
  if (refused_now) ImGui::PushStyleColor(ImGuiCol_FrameBg, kRefusedFrame);
  // No character filter: what is typed stays visible ("0x10", "abc") and is refused by name on Enter, rather
  // than silently losing its letters.
  ImGui::InputText("##v", buf, sizeof buf, ImGuiInputTextFlags_AutoSelectAll);
  if (refused_now) ImGui::PopStyleColor();
  remember_item(label);
  if (!help.empty()) tooltip(help.c_str());
  bool changed = false;
  // Applied once confirmed: Enter, Tab or focus moving elsewhere.
  if (ImGui::IsItemDeactivatedAfterEdit()) {
    const double before = *value;
    changed = commit(label, buf, value, integer, check).empty() && *value != before;
  }
  if (step > 0) {
    for (const char* b : {"-", "+"}) {
      ImGui::SameLine(0, ImGui::GetStyle().ItemInnerSpacing.x);
      if (ImGui::Button(b, ImVec2(ImGui::GetFrameHeight(), ImGui::GetFrameHeight()))) {
        const double before = *value;
        const double next = *value + (*b == '-' ? -step : step);
        changed = commit(label, field_text(next, integer), value, integer, check).empty() && *value != before;
      }
    }
  }
  ImGui::SameLine(0, ImGui::GetStyle().ItemInnerSpacing.x);
  ImGui::TextUnformatted(label.substr(0, label.find("##")).c_str());
  const auto e = errors_.find(label);
  if (e != errors_.end()) {
    ImGui::PushStyleColor(ImGuiCol_Text, kRefusedText);
    wrappedf("%s; in force: %s", e->second.c_str(), field_text(*value, integer).c_str());
    ImGui::PopStyleColor();
  }
  ImGui::PopID();
  return changed;
}

void ParamFields::sync_errors() {
  errors_.clear();
  for (const ParamSpec& p : parameter_table()) {
    const auto e = fields_.errors().find(p.label);
    if (e != fields_.errors().end()) errors_[p.key] = e->second;
  }
}

bool ParamFields::field(const std::string& key, WatermarkParams& s, double step) {
  const ParamSpec* p = find_parameter(key);
  if (!p || p->type == ParamSpec::Type::kChoice) {
    ImGui::TextDisabled("(no field for %s)", key.c_str());
    return false;
  }
  const std::string help = p->help + "\n" + p->key + ": " + parameter_range(*p) + ", default " + parameter_default(*p) +
                           (p->unit.empty() ? "" : " " + p->unit);
  if (p->type == ParamSpec::Type::kBool) {
    bool b = p->get(s) != 0;
    const bool edited = ImGui::Checkbox(p->label.c_str(), &b);
    remember_item(p->label);
    tooltip(help.c_str());
    if (edited) p->set(s, b ? 1 : 0);
    return edited;
  }
  double v = p->get(s);
  const bool integer = p->type == ParamSpec::Type::kInt;
  const bool changed = fields_.field(p->label, &v, integer, [p](double x) { return check_parameter(*p, x, p->label); },
                                     help, integer && step == 0 ? 0 : step);
  if (changed) p->set(s, v);
  sync_errors();
  return changed;
}

std::string ParamFields::type(const std::string& key, const std::string& text, WatermarkParams& s) {
  const ParamSpec* p = find_parameter(key);
  if (!p) throw InvalidParameter("no parameter field \"" + key + "\" (see docs/parameters.md)");
  if (p->type == ParamSpec::Type::kChoice || p->type == ParamSpec::Type::kBool) {
    WatermarkParams copy = s;
    try {
      set_parameter_text(copy, *p, text, "", p->label);
    } catch (const ParameterError& e) {
      return e.what();
    }
    s = copy;
    return "";
  }
  double v = p->get(s);
  const std::string problem = fields_.commit(p->label, text, &v, p->type == ParamSpec::Type::kInt,
                                             [p](double x) { return check_parameter(*p, x, p->label); });
  if (problem.empty()) p->set(s, v);
  sync_errors();
  return problem;
}

}  // namespace hwm::app
