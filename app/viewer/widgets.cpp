#include "viewer/widgets.h"

#include <imgui.h>

#include <cstdio>

namespace hwm::app {

void tooltip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

bool input_double(const char* label, double* v, const char* help, double step, const char* fmt) {
  const bool changed = ImGui::InputDouble(label, v, step, step * 10, fmt);
  tooltip(help);
  return changed;
}

bool input_text(const char* label, std::string* v, const char* help) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, "%s", v->c_str());
  const bool changed = ImGui::InputText(label, buf, sizeof buf);
  if (changed) *v = buf;
  tooltip(help);
  return changed;
}

bool input_int(const char* label, int* v, const char* help) {
  const bool changed = ImGui::InputInt(label, v);
  tooltip(help);
  return changed;
}

}  // namespace hwm::app
