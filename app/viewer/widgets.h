// Small ImGui helpers shared by the viewer's panels: a tooltip on the last item, labelled fields for
// doubles, ints and strings with a tooltip each, text wrapped at spaces, and the clipped-width measure.
#pragma once

#include <imgui.h>

#include <string>

namespace hwm::app {

void tooltip(const char* text);
bool input_double(const char* label, double* v, const char* help, double step = 0, const char* fmt = "%.6g");
bool input_text(const char* label, std::string* v, const char* help);
bool input_int(const char* label, int* v, const char* help);

// Text wrapped at spaces only, to the width left in the current window (text_wrap.h), in `color` if given.
void wrapped(const std::string& text, const float* color_rgba = nullptr);
// printf-style wrapped().
void wrappedf(const char* fmt, ...) IM_FMTARGS(1);

// How far items of the current window reach beyond its right edge, in pixels (0 when nothing is clipped);
// the largest such value of the frame is kept for the script report's "overflow_px".
float overflow_px();

}  // namespace hwm::app
