// Files in and out. Outputs are written atomically: to a temporary file in the destination folder, then
// renamed over the destination, so a failed or interrupted write never leaves a half-written file or
// destroys an old one. Inputs are read whole (mapped where the file allows), .gz inflated within a bound
// against gzip bombs; same_file tells whether two paths name one file (outputs never replace inputs).
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace hwm {

// Writes `content` to `path` atomically; throws Error naming the path on failure.
void write_file_atomically(const std::string& path, std::string_view content);

// The same in pieces, for outputs formatted a buffer at a time (a mesh of millions of vertices is never held
// as one string): the pieces go to the temporary file, commit() syncs it and renames it over `path`. Destroyed
// without commit() (an exception while formatting), the writer removes the temporary and `path` is untouched.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void write(std::string_view piece);
  void commit();

 private:
  [[noreturn]] void fail(int err);
  std::string path_, tmp_;
  int fd_ = -1;
  bool committed_ = false;
};

// A .gz file may inflate to at most kGzipMaxRatio times its size plus kGzipAllowanceBytes.
inline constexpr unsigned long long kGzipMaxRatio = 32;
inline constexpr unsigned long long kGzipAllowanceBytes = 16ULL << 20;

// Reads a whole file (decompressing .gz files, bounded as above); throws MeshError naming the path on failure.
// `bound`, when given, sees the first 64 KiB inflated (or all of it, if less) and may return a tighter limit
// for the whole (0: none), as the mesh reader does from an OFF or PLY header's counts.
using InflateBound = std::function<unsigned long long(std::string_view prefix)>;
std::string read_file(const std::string& path, const InflateBound& bound = {});
// The same bytes without a copy where possible: a plain regular file is mapped read-only (the page cache's own
// pages, touched once by the parser; no buffer of the file's size is allocated or filled), a .gz file or one
// that cannot be mapped (a pipe, an empty file) is read as read_file does. The file must not be truncated by
// another program while the view is in use (the mapping would then fault).
class FileBytes {
 public:
  explicit FileBytes(const std::string& path, const InflateBound& bound = {});
  ~FileBytes();
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  std::string_view view() const { return map_ ? std::string_view(map_, size_) : std::string_view(text_); }

 private:
  std::string text_;
  const char* map_ = nullptr;
  size_t size_ = 0;
};
// Inflates gzip data held in memory (concatenated members one after the other), bounded as above; `name`
// names it in the errors. read_file uses it for .gz files.
std::string inflate_gzip(std::string_view compressed, const std::string& name, const InflateBound& bound = {});

// True when both paths name the same existing file (used to refuse overwriting an input).
bool same_file(const std::string& a, const std::string& b);

}  // namespace hwm
