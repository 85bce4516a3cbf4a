// Outputs are written atomically: to a temporary file in the destination folder, then renamed over the
// destination, so a failed or interrupted write never leaves a half-written file or destroys an old one.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace hwm {

// Writes `content` to `path` atomically; throws Error naming the path on failure.
void write_file_atomically(const std::string& path, std::string_view content);

// A .gz file may inflate to at most kGzipMaxRatio times its size plus kGzipAllowanceBytes.
inline constexpr unsigned long long kGzipMaxRatio = 32;
inline constexpr unsigned long long kGzipAllowanceBytes = 16ULL << 20;

// Reads a whole file (decompressing .gz files, bounded as above); throws MeshError naming the path on failure.
// `bound`, when given, sees the first 64 KiB inflated (or all of it, if less) and may return a tighter limit
// for the whole (0: none), as the mesh reader does from an OFF or PLY header's counts.
using InflateBound = std::function<unsigned long long(std::string_view prefix)>;
std::string read_file(const std::string& path, const InflateBound& bound = {});
// Inflates gzip data held in memory (concatenated members one after the other), bounded as above; `name`
// names it in the errors. read_file uses it for .gz files.
std::string inflate_gzip(std::string_view compressed, const std::string& name, const InflateBound& bound = {});

// True when both paths name the same existing file (used to refuse overwriting an input).
bool same_file(const std::string& a, const std::string& b);

}  // namespace hwm
