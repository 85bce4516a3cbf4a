// Small ImGui helpers shared by the viewer's panels: a tooltip on the last item, labelled fields for
// doubles, ints and strings with a tooltip each, text wrapped at spaces, the clipped-width measure, and the
// record of where the widgets were drawn (by label), which GUI scripts aim their clicks and typing at.
#pragma once

#include <imgui.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace hwm::app {

void tooltip(const char* text);
bool input_double(const char* label, double* v, const char* help, double step = 0, const char* fmt = "%.6g");
bool input_text(const char* label, std::string* v, const char* help);
bool input_int(const char* label, int* v, const char* help);

// Text wrapped at spaces only, to the width left in the current window (text_wrap.h), in `color` if given.
void wrapped(const std::string& text, const float* color_rgba = nullptr);
// printf-style wrapped().
void wrappedf(const char* fmt, ...) IM_FMTARGS(1);
// One line that never grows: cut at a space with "..." where it would pass the window's edge, the whole text
// in its tooltip (status lines that must not move what is below them).
void one_line(const std::string& text, const ImVec4& color);

// How far items of the current window reach beyond its right edge, in pixels (0 when nothing is clipped);
// the largest such value of the frame is kept for the script report's "overflow_px".
float overflow_px();

// Where a widget was drawn: its screen rectangle (x0, y0, x1, y1) and whether it took input.
struct ItemRecord {
  std::array<float, 4> rect{};
  bool enabled = true, visible = true;  // visible: not scrolled out of its window
  long long frame = 0;
};
// Records the last item under `name` (its label as shown, "##..." included) for this frame.
void remember_item(const std::string& name);
// The record of `name` if it was drawn in the last two frames.
std::optional<ItemRecord> item_record(const std::string& name);
// The next time `name` is drawn, its window scrolls to show it (as a user scrolls to a widget to click it).
void scroll_to_item(const std::string& name);
// The names drawn in the last two frames (a script's "no widget" message lists them).
std::vector<std::string> recent_items();
// A field holding a refused value: its frame, and the message under it.
inline const ImVec4 kRefusedFrame{0.55f, 0.12f, 0.10f, 1}, kRefusedText{1, 0.45f, 0.35f, 1};
// ImGui::Button, remembered under its label.
bool button(const char* label);

}  // namespace hwm::app
