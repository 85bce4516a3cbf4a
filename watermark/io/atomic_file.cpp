#include "io/atomic_file.h"

#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <memory>
#include <random>
#include <system_error>
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include "core/error.h"

namespace hwm {

namespace fs = std::filesystem;

namespace {

// Removes the temporary files that killed writers of `target` left in `dir` (".NAME.tmp.PID.N" whose PID no
// longer runs), so that a write after a crash leaves the folder as clean as one that never failed.
void remove_stale_temporaries(const fs::path& dir, const std::string& target_name) {
  const std::string prefix = "." + target_name + ".tmp.";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running (or not ours)
    std::error_code rm;
    fs::remove(it->path(), rm);
  }
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(const std::string& path) : path_(path) {
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir)) throw Error(path + ": cannot write: folder " + dir.string() + " does not exist");
  remove_stale_temporaries(dir, target.filename().string());
  // The temporary name only needs to be unique, not secret or reproducible.
  tmp_ = (dir / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                 std::to_string(reinterpret_cast<std::uintptr_t>(this) & 0xffff)))
             .string();
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) throw Error(path + ": cannot write: " + std::generic_category().message(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

void AtomicFileWriter::fail(int err) {
  ::close(fd_);
  fd_ = -1;
  std::error_code ec;
  fs::remove(tmp_, ec);
  throw Error(path_ + ": write failed: " + (err ? std::generic_category().message(err) : std::string("disk full?")) +
              " (nothing was written; an earlier file of that name is unchanged)");
}

void AtomicFileWriter::write(std::string_view piece) {
  if (fd_ < 0) throw Error(path_ + ": internal: write after commit or failure");
  // In slices of at most 1 MiB: the kernel copies a large buffer into the page cache far more slowly than
  // the same bytes in pieces.
  while (!piece.empty()) {
    const size_t n = std::min<size_t>(piece.size(), 1 << 20);
    const ssize_t w = ::write(fd_, piece.data(), n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) fail(w < 0 ? errno : 0);
    piece.remove_prefix(static_cast<size_t>(w));
  }
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw Error(path_ + ": internal: commit after commit or failure");
  if (::fsync(fd_) != 0) fail(errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw Error(path_ + ": write failed: " + std::generic_category().message(err) +
                " (nothing was written; an earlier file of that name is unchanged)");
  }
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) {
    fs::remove(tmp_, ec);
    throw Error(path_ + ": cannot replace file: " + ec.message());
  }
  committed_ = true;
}

void write_file_atomically(const std::string& path, std::string_view content) {
  AtomicFileWriter w(path);
  w.write(content);
  w.commit();
}

namespace {

// The whole file in one buffer, read straight into it (no intermediate copy): one read() call per chunk the
// kernel hands back, until the end of the file (which may have grown since its size was taken).
std::string read_plain(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw MeshError(path + ": cannot open for reading: " + std::generic_category().message(errno));
  struct stat st {};
  const size_t expected = ::fstat(fd, &st) == 0 && st.st_size > 0 ? static_cast<size_t>(st.st_size) : 0;
  std::string out;
  out.resize(expected + 1);  // one byte more: the end of the file is seen without a second buffer
  size_t used = 0;
  while (true) {
    if (used == out.size()) out.resize(out.size() * 2 + 4096);
    const ssize_t n = ::read(fd, out.data() + used, out.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw MeshError(path + ": read error: " + std::generic_category().message(err));
    }
    if (n == 0) break;
    used += static_cast<size_t>(n);
  }
  ::close(fd);
  out.resize(used);
  return out;
}

void check_readable(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MeshError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw MeshError(path + ": is a folder, not a mesh file");
}

}  // namespace

FileBytes::FileBytes(const std::string& path, const InflateBound& bound) {
  check_readable(path);
  const bool gz = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  if (!gz) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw MeshError(path + ": cannot open for reading: " + std::generic_category().message(errno));
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      void* p = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p != MAP_FAILED) {
        map_ = static_cast<const char*>(p);
        size_ = static_cast<size_t>(st.st_size);
      }
    }
    ::close(fd);
    if (map_) return;
  }
  text_ = read_file(path, bound);
}

FileBytes::~FileBytes() {
  if (map_) ::munmap(const_cast<char*>(map_), size_);
}

std::string read_file(const std::string& path, const InflateBound& bound) {
  check_readable(path);
  const bool gz = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  std::string raw = read_plain(path);
  if (gz) return inflate_gzip(raw, path, bound);
  return raw;  // moved, not copied (a conditional expression copied the whole file)
}

std::string inflate_gzip(std::string_view compressed, const std::string& name, const InflateBound& bound) {
  // A gzip bomb is stopped by the ratio: mesh text compresses 3 to 10 times, a bomb a thousand times.
  unsigned long long limit = kGzipAllowanceBytes + kGzipMaxRatio * compressed.size();
  bool bounded = !bound;
  std::string why = std::to_string(kGzipMaxRatio) + " times its compressed size plus " +
                    std::to_string(kGzipAllowanceBytes >> 20) + " MiB";
  // The trailer's ISIZE (the inflated size modulo 2^32) sizes the buffer once, so that it never doubles.
  unsigned long long isize = 0;
  if (compressed.size() >= 18) {
    const auto* t = reinterpret_cast<const unsigned char*>(compressed.data() + compressed.size() - 4);
    isize = t[0] | t[1] << 8 | t[2] << 16 | static_cast<unsigned long long>(t[3]) << 24;
  }
  std::string out;
  out.reserve(static_cast<size_t>(std::min<unsigned long long>(limit, std::max<unsigned long long>(isize, 4 * compressed.size())) + 1));
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw MeshError(name + ": cannot start gzip decompression");
  const std::unique_ptr<z_stream, int (*)(z_stream*)> guard(&z, inflateEnd);
  if (compressed.size() > 0xffffffffULL) throw MeshError(name + ": compressed file over 4 GiB; decompress it first");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  z.avail_in = static_cast<uInt>(compressed.size());
  char buf[1 << 16];
  while (true) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    const int rc = inflate(&z, Z_NO_FLUSH);
    const size_t n = sizeof buf - z.avail_out;
    if (!bounded && (out.size() + n >= (1u << 16) || rc == Z_STREAM_END)) {
      bounded = true;
      std::string prefix = out;
      prefix.append(buf, n);
      const unsigned long long b = bound(prefix);
      if (b > 0 && b < limit) limit = b, why = "what its header's counts can take";
    }
    if (out.size() + n > limit)
      throw MeshError(name + ": inflates to more than " + std::to_string(limit) + " bytes (" + why +
                      "): refused as a likely gzip bomb; decompress it yourself if it is genuine");
    out.append(buf, n);
    if (rc == Z_OK) continue;
    if (rc == Z_STREAM_END) {
      if (z.avail_in == 0) break;
      // Zero padding after the last member (tape and some archivers add it) is ignored, as gzip does.
      const std::string_view rest(reinterpret_cast<const char*>(z.next_in), z.avail_in);
      if (rest.find_first_not_of('\0') == std::string_view::npos) break;
      // Concatenated gzip members (as `cat a.gz b.gz` makes them) are read one after the other.
      if (inflateReset(&z) != Z_OK) throw MeshError(name + ": corrupt gzip data");
      continue;
    }
    if (rc == Z_BUF_ERROR && z.avail_in == 0) throw MeshError(name + ": truncated gzip data");
    throw MeshError(name + ": corrupt gzip data (" + std::string(z.msg ? z.msg : "inflate error " + std::to_string(rc)) + ")");
  }
  return out;
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace hwm
