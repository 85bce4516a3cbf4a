#include "io/atomic_file.h"

#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <random>
#include <system_error>
#include <unistd.h>

#include "core/error.h"

namespace hwm {

namespace fs = std::filesystem;

void write_file_atomically(const std::string& path, std::string_view content) {
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir)) throw Error(path + ": cannot write: folder " + dir.string() + " does not exist");
  // The temporary name only needs to be unique, not secret or reproducible.
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                              std::to_string(reinterpret_cast<std::uintptr_t>(&content) & 0xffff));
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw Error(path + ": cannot write: " + std::generic_category().message(errno));
    const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
    const bool flushed = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
    std::fclose(f);
    if (!ok || !flushed) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(path + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path + ": cannot replace file: " + ec.message());
  }
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MeshError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw MeshError(path + ": is a folder, not a mesh file");
  const bool gz = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  if (gz) {
    // A gzip bomb is stopped by the ratio: mesh text compresses 3 to 10 times, a bomb a thousand times.
    const unsigned long long compressed = fs::file_size(path, ec);
    const unsigned long long limit = kGzipAllowanceBytes + kGzipMaxRatio * compressed;
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f) throw MeshError(path + ": cannot open");
    // The gzip trailer's ISIZE (the inflated size modulo 2^32) sizes the buffer once, so it never doubles.
    unsigned long long isize = 0;
    if (std::FILE* raw = std::fopen(path.c_str(), "rb")) {
      unsigned char t[4] = {0, 0, 0, 0};
      if (compressed >= 18 && std::fseek(raw, -4, SEEK_END) == 0 && std::fread(t, 1, 4, raw) == 4)
        isize = t[0] | t[1] << 8 | t[2] << 16 | static_cast<unsigned long long>(t[3]) << 24;
      std::fclose(raw);
    }
    std::string out;
    out.reserve(static_cast<size_t>(std::min<unsigned long long>(limit, std::max(isize, 4 * compressed)) + 1));
    char buf[1 << 16];
    int n;
    while ((n = gzread(f, buf, sizeof buf)) > 0) {
      if (out.size() + n > limit) {
        gzclose(f);
        throw MeshError(path + ": inflates to more than " + std::to_string(limit) + " bytes (" +
                        std::to_string(kGzipMaxRatio) + " times its compressed size plus " +
                        std::to_string(kGzipAllowanceBytes >> 20) +
                        " MiB): refused as a likely gzip bomb; decompress it yourself if it is genuine");
      }
      out.append(buf, n);
    }
    int err = 0;
    const char* msg = gzerror(f, &err);
    gzclose(f);
    if (n < 0 || (err != Z_OK && err != Z_STREAM_END))
      throw MeshError(path + ": corrupt or truncated gzip data (" + std::string(msg ? msg : "?") + ")");
    return out;
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw MeshError(path + ": cannot open for reading: " + std::generic_category().message(errno));
  std::string out;
  const auto size = fs::file_size(path, ec);
  if (!ec) out.reserve(static_cast<size_t>(size));
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  const bool failed = std::ferror(f);
  std::fclose(f);
  if (failed) throw MeshError(path + ": read error: " + std::generic_category().message(errno));
  return out;
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace hwm
