#pragma once
/// @file
/// @brief Whole-file reads and atomic file writes (POSIX): `write_file_atomic` (a temporary file
/// in the same directory, `fsync`ed, then renamed over the target, so readers see the old file or
/// the new one, never a mix), `read_file_bytes`, `read_text_file`, and `IoError`, thrown with the
/// path and the OS error when a file cannot be opened, written, synced or renamed.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#include "armxfer/core/error.hpp"
#include "armxfer/core/random.hpp"
#include "armxfer/io/binary/bytes.hpp"

namespace armxfer {

/// Thrown when a file cannot be opened, written, synced or renamed; names the path and the OS error.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

/// `strerror`-style text of an errno value.
inline std::string errno_text(int err) { return std::generic_category().message(err); }

/// A name for a temporary file next to `target`: `.<name>.tmp.<pid>.<16 hex digits>`.
inline std::filesystem::path temp_path_for(const std::filesystem::path& target) {
  static std::atomic<std::uint64_t> counter{0};
  const auto now = static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  const std::uint64_t mix = splitmix64(now ^ splitmix64(counter.fetch_add(1) + 0x51ED270B27A3F4C9ull) ^
                                       reinterpret_cast<std::uintptr_t>(&counter));
  constexpr char hex[] = "0123456789abcdef";
  std::string suffix(16, '0');
  for (int i = 0; i < 16; ++i) suffix[static_cast<std::size_t>(i)] = hex[(mix >> (4 * i)) & 0xF];
  std::string name(1, '.');  // built by appending: GCC 12 warns falsely (-Wrestrict) on "." + std::string
  name.append(target.filename().string()).append(".tmp.").append(std::to_string(::getpid())).append(1, '.');
  name.append(suffix);
  return target.parent_path() / name;
}

}  // namespace detail

/// Writes `data` to `path` atomically: to a temporary file in the same directory (named with the
/// process id and a random suffix), flushed and `fsync`ed, then renamed over `path` (POSIX
/// `rename` is atomic), and the directory is synced. Readers see the old file or the new one,
/// never a mix.
///
/// The directory must exist (it is not created). Throws `IoError` naming the path and the OS error
/// on any failure, after removing the temporary file; the old file is then left intact.
inline void write_file_atomic(const std::filesystem::path& path, std::span<const std::byte> data) {
  namespace fs = std::filesystem;
  if (path.filename().empty()) throw IoError(concat("cannot write ", path, ": not a file name"));
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw IoError(concat("cannot write ", path, ": directory ", dir, " does not exist"));
  }
  fs::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 16 && fd < 0; ++attempt) {
    tmp = detail::temp_path_for(path);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    const int err = errno;
    throw IoError(concat("cannot write ", path, ": cannot create temporary file ", tmp, ": ", detail::errno_text(err)));
  }
  auto fail = [&](std::string_view step, int err) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw IoError(concat("cannot write ", path, ": ", step, " failed: ", detail::errno_text(err)));
  };
  const std::byte* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ::ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("fsync", errno);
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) fail("close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("rename", errno);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {  // best effort: make the rename itself durable
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

/// `write_file_atomic` for text.
inline void write_file_atomic(const std::filesystem::path& path, std::string_view text) {
  write_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

/// The whole content of `path`; throws `IoError` naming the path when it cannot be read.
inline Bytes read_file_bytes(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw IoError(concat("cannot read ", path, ": ", detail::errno_text(err)));
  }
  Bytes out;
  struct ::stat st {};
  if (::fstat(fd, &st) == 0 && st.st_size > 0) out.reserve(static_cast<std::size_t>(st.st_size));
  std::array<std::byte, 1 << 16> buf{};
  while (true) {
    const ::ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw IoError(concat("cannot read ", path, ": ", detail::errno_text(err)));
    }
    if (n == 0) break;
    out.insert(out.end(), buf.begin(), buf.begin() + n);
  }
  ::close(fd);
  return out;
}

/// The whole content of `path` as text; throws `IoError` naming the path when it cannot be read.
inline std::string read_text_file(const std::filesystem::path& path) {
  const Bytes bytes = read_file_bytes(path);
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

}  // namespace armxfer
