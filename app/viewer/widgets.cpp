#include "viewer/widgets.h"

#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "viewer/text_wrap.h"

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

void wrapped(const std::string& text, const float* c) {
  const float width = std::max(40.0f, ImGui::GetContentRegionAvail().x);
  const auto lines = wrap_words(text, width, [](std::string_view s) {
    return ImGui::CalcTextSize(s.data(), s.data() + s.size()).x;
  });
  for (const std::string& l : lines) {
    if (c) ImGui::TextColored(ImVec4(c[0], c[1], c[2], c[3]), "%s", l.c_str());
    else ImGui::TextUnformatted(l.c_str());
  }
}

void wrappedf(const char* fmt, ...) {
  char buf[4096];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  wrapped(buf);
}

float overflow_px() {
  const ImGuiWindow* w = ImGui::GetCurrentWindow();
  return std::max(0.0f, w->DC.CursorMaxPos.x - w->WorkRect.Max.x);
}

}  // namespace hwm::app
