// Numbers as hwm's text writers print them: the shortest decimal that reads back bit for bit, or
// `precision` significant digits (mesh_io.cpp's writers and mesh_asset.cpp's splices print the same text).
#pragma once

#include <charconv>
#include <string>

#include "core/vec3.h"

namespace hwm {

inline void append_double(std::string& out, double v, int precision) {
  char buf[64];
  const std::to_chars_result r = precision > 0 ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision)
                                               : std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// "x y z".
inline void append_point(std::string& out, const Vec3& p, int precision) {
  append_double(out, p.x, precision);
  out += ' ';
  append_double(out, p.y, precision);
  out += ' ';
  append_double(out, p.z, precision);
}

}  // namespace hwm
