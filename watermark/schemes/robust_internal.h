// What robust.cpp (the plan and the marker), robust_extract.cpp (blind extraction) and robust_informed.cpp
// (the informed reading) share, and nothing else includes.
#pragma once

#include <cstdint>
#include <vector>

#include "schemes/robust.h"

namespace hwm::robust_detail {

// Rings of the smoothed primitive the options ask for on a hierarchy of `levels` levels (0: the norm).
int primitive_rings(int levels, const RobustOptions& o);
int primitive_rings(const Hierarchy& h, const RobustOptions& o);

// What the quantiser reads per coarsest edge: |c|, or |cbar| with the smoothed primitive.
std::vector<double> primitive_values(const Hierarchy& h, const RobustPlan& p);

// Decodes one plan (one synchronisation hypothesis) from the edges' primitive values. `erased` (per edge,
// optional): edges that read nothing (informed extraction).
RobustExtraction decode_plan(const std::vector<double>& value, const RobustPlan& p, const RobustOptions& o,
                             const std::vector<std::uint8_t>* erased = nullptr);

}  // namespace hwm::robust_detail
