// Small ImGui helpers shared by the viewer's panels: a tooltip on the last item and labelled fields for
// doubles, ints and strings with a tooltip each.
#pragma once

#include <string>

namespace hwm::app {

void tooltip(const char* text);
bool input_double(const char* label, double* v, const char* help, double step = 0, const char* fmt = "%.6g");
bool input_text(const char* label, std::string* v, const char* help);
bool input_int(const char* label, int* v, const char* help);

}  // namespace hwm::app
