// The colour bar drawn next to a heatmap (ticks at 1-2-5 steps, %g labels, a title) and the legend of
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

// A transparent-background image `height` pixels high; `scale` multiplies the text size.
Image make_colorbar(Colormap map, float lo, float hi, const std::string& title, int height, int scale = 2);

}  // namespace hwm::engine
