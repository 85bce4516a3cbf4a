// Line breaking for the viewer's messages and results: only at spaces (Dear ImGui's own wrapping also
// breaks after '.', ',' and ';', which split numbers such as 1.051e-3 and lists of ids across lines),
// with a token wider than the line alone broken by characters. Kept free of ImGui so that it is tested
// on its own: `width_of` measures a piece of text in the same units as `max_width`.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace hwm::app {

std::vector<std::string> wrap_words(std::string_view text, float max_width,
                                    const std::function<float(std::string_view)>& width_of);

}  // namespace hwm::app
