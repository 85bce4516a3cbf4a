// The format a file name says: its extension, lowercase, a trailing .gz ignored (".obj" for "A.OBJ.gz").
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace hwm {

inline std::string lower_extension(const std::string& path) {
  std::string p = path;
  if (p.size() > 3 && p.compare(p.size() - 3, 3, ".gz") == 0) p.resize(p.size() - 3);
  std::string ext = std::filesystem::path(p).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace hwm
