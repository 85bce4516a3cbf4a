// What the readers of the mesh formats share (mesh_io.cpp, read_off.cpp, read_obj.cpp, read_ply.cpp,
// read_stl.cpp), and nothing else includes: the line tokenizer, number parsing with the file's line in every
// message, polygons, the checks against forged counts; and the readers parse_mesh dispatches to.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/mesh_asset.h"
#include "io/mesh_io.h"

namespace hwm::io_detail {

// Line-oriented tokenizer over an in-memory file with line numbers for error messages.
class Lines {
 public:
  explicit Lines(std::string_view data) : data_(data) {}
  bool next(std::string_view& line) {
    while (pos_ < data_.size()) {
      size_t end = data_.find('\n', pos_);
      if (end == std::string_view::npos) end = data_.size();
      line = data_.substr(pos_, end - pos_);
      pos_ = end + 1;
      ++number_;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      return true;
    }
    return false;
  }
  int number() const { return number_; }
  size_t position() const { return pos_; }

 private:
  std::string_view data_;
  size_t pos_ = 0;
  int number_ = 0;
};

// Throws MeshError "PATH: WHAT".
[[noreturn]] void fail(const std::string& path, const std::string& what);
bool is_space(char c);
// Splits a line into whitespace-separated tokens, stopping at a '#' comment.
void split(std::string_view line, std::vector<std::string_view>& tokens);
// A colour channel from a number (clamped to 0..255; 0 for a non-finite value).
std::uint8_t to_channel(double x);
std::errc parse_all(std::string_view s, double& v);
std::errc parse_all(std::string_view s, long long& v);
// A number that must be the whole token; MeshError naming the file and line otherwise.
double parse_double(std::string_view s, const std::string& path, int line);
long long parse_int(std::string_view s, const std::string& path, int line);
// A face of any size: a triangle, or a polygon fan-triangulated (options.triangulate) or refused.
void add_polygon(Mesh& m, const std::vector<int>& poly, const ReadOptions& opt, const std::string& path, int line);
void note_extra(FileCapture& c, const std::string& what);
void check_vertex_limit(long long nv, const ReadOptions& opt, const std::string& path);
void check_counts_fit(long double needed, size_t available, const std::string& what, const std::string& path);

Mesh read_off(std::string_view data, const std::string& path, const ReadOptions& opt);
Mesh read_obj(std::string_view data, const std::string& path, const ReadOptions& opt);
Mesh read_ply(std::string_view data, const std::string& path, const ReadOptions& opt);
Mesh read_stl(std::string_view data, const std::string& path, const ReadOptions& opt);

}  // namespace hwm::io_detail
