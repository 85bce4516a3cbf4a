#include "viewer/widgets.h"

#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <map>

#include "viewer/text_wrap.h"

namespace hwm::app {

void tooltip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

bool input_double(const char* label, double* v, const char* help, double step, const char* fmt) {
  const bool changed = ImGui::InputDouble(label, v, step, step * 10, fmt);
  remember_item(label);
  tooltip(help);
  return changed;
}

bool input_text(const char* label, std::string* v, const char* help) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, "%s", v->c_str());
  const bool changed = ImGui::InputText(label, buf, sizeof buf);
  if (changed) *v = buf;
  remember_item(label);
  tooltip(help);
  return changed;
}

bool input_int(const char* label, int* v, const char* help) {
  const bool changed = ImGui::InputInt(label, v);
  remember_item(label);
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

void one_line(const std::string& text, const ImVec4& color) {
  const float width = std::max(40.0f, ImGui::GetContentRegionAvail().x);
  std::string shown = text;
  if (ImGui::CalcTextSize(text.c_str()).x > width) {
    const float dots = ImGui::CalcTextSize("...").x;
    size_t cut = text.size();
    while (cut > 0 && (text[cut - 1] != ' ' || ImGui::CalcTextSize(text.c_str(), text.c_str() + cut).x + dots > width))
      --cut;
    shown = (cut > 0 ? text.substr(0, cut - 1) : std::string()) + "...";
  }
  ImGui::TextColored(color, "%s", shown.c_str());
  if (shown != text && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text.c_str());
}

float overflow_px() {
  const ImGuiWindow* w = ImGui::GetCurrentWindow();
  return std::max(0.0f, w->DC.CursorMaxPos.x - w->WorkRect.Max.x);
}

namespace {
std::map<std::string, ItemRecord>& items() {
  static std::map<std::string, ItemRecord> m;
  return m;
}
std::string& scroll_target() {
  static std::string s;
  return s;
}
}  // namespace

void scroll_to_item(const std::string& name) { scroll_target() = name; }

void remember_item(const std::string& name) {
  const ImGuiContext& g = *ImGui::GetCurrentContext();
  const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
  ItemRecord& r = items()[name];
  r.rect = {lo.x, lo.y, hi.x, hi.y};
  r.enabled = (g.CurrentItemFlags & ImGuiItemFlags_Disabled) == 0;
  r.visible = ImGui::IsItemVisible();
  r.frame = ImGui::GetFrameCount();
  if (scroll_target() == name) {
    ImGui::SetScrollHereY(0.5f);
    scroll_target().clear();
  }
}

std::optional<ItemRecord> item_record(const std::string& name) {
  const auto it = items().find(name);
  if (it == items().end() || it->second.frame + 1 < ImGui::GetFrameCount()) return std::nullopt;
  return it->second;
}

std::vector<std::string> recent_items() {
  std::vector<std::string> names;
  for (const auto& [name, r] : items())
    if (r.frame + 1 >= ImGui::GetFrameCount()) names.push_back(name);
  return names;
}

bool button(const char* label) {
  const bool pressed = ImGui::Button(label);
  remember_item(label);
  return pressed;
}

}  // namespace hwm::app
