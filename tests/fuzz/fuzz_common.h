// Shared by the libFuzzer targets (tests/fuzz, docs/reliability.md): every hwm::Error is an expected,
// named refusal; anything else (a crash, a sanitizer report, another exception, a hang) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"
#include "io/mesh_io.h"

namespace hwm::fuzz {

inline std::string_view as_view(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Parses `data` as a file named `name` (its extension picks the reader) with limits that keep one input
// fast, the way `hwm info` reads (lenient, triangulating, no validation), then validates the result as the
// other commands do.
inline void read_both_ways(std::string_view data, const std::string& name) {
  ReadOptions lenient;
  lenient.triangulate = true;
  lenient.validate = false;
  lenient.lenient = true;
  lenient.max_vertices = 100000;
  ReadReport report;
  lenient.report = &report;
  try {
    const Mesh m = parse_mesh(data, name, lenient);
    validate_mesh(m, name);
  } catch (const Error&) {
  }
  ReadOptions strict;
  strict.max_vertices = 100000;
  try {
    parse_mesh(data, name, strict);
  } catch (const Error&) {
  }
}

}  // namespace hwm::fuzz
