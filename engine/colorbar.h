// The colour bar drawn next to a heatmap (ticks at 1-2-5 steps, %g labels, labelled ends, a title and unit) and the legend of
// the categorical authentication map, rasterised on the CPU so the window and the offscreen renders show
// the same pixels.
#pragma once

#include <string>
#include <vector>

#include "engine/colormap.h"
#include "engine/image.h"

namespace hwm::engine {

// "Nice" tick values covering [lo, hi], about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count = 5);

// A transparent-background image `height` pixels high; `scale` multiplies the text size. The bar's two ends
// carry the exact range (the lowest and highest value mapped, "min ..." / "max ..."), the ticks between them
// skip what would collide with those, and `unit` (if any) stands under the title.
Image make_colorbar(Colormap map, float lo, float hi, const std::string& title, int height, int scale = 2,
                    const std::string& unit = "");

}  // namespace hwm::engine
