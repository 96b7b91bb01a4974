#pragma once
/// @file
/// @brief Byte buffers, atomic file writes, and the versioned, checksummed armxfer container.
///
/// ## Byte encoding (`ByteWriter` / `ByteReader`)
/// All multi-byte values are little-endian whatever the host. Scalars are written as their bytes
/// (`bool` as one byte 0 or 1). A string is a `u64` length then its bytes. A dense Eigen matrix or
/// array is a one-byte scalar type code, `i64` rows, `i64` cols, then the coefficients in
/// column-major order (whatever the object's storage order). A `std::vector` of scalars is the
/// type code, a `u64` count, then the elements. An `Rng` is its four `u64` state words.
///
/// ## Container file (`save_container` / `load_container`)
/// | bytes | content |
/// | --- | --- |
/// | 8 | magic `89 41 52 4D 58 46 45 52` (`\x89ARMXFER`; the high first byte catches 7-bit and text-mode damage) |
/// | 4 | `u32` format version, `container_format_version` (1) |
/// | 8 + n | kind string (`u64` length + bytes), e.g. `ppo-checkpoint`, `aligned-dataset`, `mapping` |
/// | 8 + n | shape tag string, e.g. `obs=4 act=2 policy=4-64-64-2` |
/// | 8 | `u64` payload length |
/// | len | payload |
/// | 4 | `u32` CRC-32 (IEEE) of every byte before it |
///
/// Loading checks, in order: magic, version, that the header and then payload are complete,
/// that nothing follows the checksum, the checksum, the kind, the shape tag. Each refusal is a
/// `FormatError` naming the file and the check that failed.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cerrno>
#include <chrono>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/core/random.hpp"
#include "armxfer/io/checksum.hpp"

namespace armxfer {

/// A growable byte buffer.
using Bytes = std::vector<std::byte>;

/// Thrown when a file cannot be opened, written, synced or renamed; names the path and the OS error.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A scalar type the byte encoding stores: `bool`, integers, `float`, `double`.
template <class T>
concept BinaryScalar = std::is_same_v<T, bool> || std::is_integral_v<T> || std::is_same_v<T, float> ||
                       std::is_same_v<T, double>;

namespace detail {

/// One-byte code naming a scalar type: high nibble kind (1 unsigned, 2 signed, 3 float, 4 bool),
/// low nibble size in bytes.
template <BinaryScalar T>
constexpr std::uint8_t scalar_code() noexcept {
  if constexpr (std::is_same_v<T, bool>) {
    return 0x41;
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<std::uint8_t>(0x30 | sizeof(T));
  } else if constexpr (std::is_signed_v<T>) {
    return static_cast<std::uint8_t>(0x20 | sizeof(T));
  } else {
    return static_cast<std::uint8_t>(0x10 | sizeof(T));
  }
}

/// Name of a scalar type code for error messages (`float32`, `int64`, ...).
inline std::string scalar_code_name(std::uint8_t code) {
  const unsigned size = code & 0x0Fu;
  switch (code >> 4) {
    case 1: return concat("uint", 8 * size);
    case 2: return concat("int", 8 * size);
    case 3: return concat("float", 8 * size);
    case 4: return "bool";
    default: return concat("unknown type code ", static_cast<unsigned>(code));
  }
}

/// Stores `value` little-endian at `dst`.
template <BinaryScalar T>
inline void store_le(std::byte* dst, T value) noexcept {
  if constexpr (std::is_same_v<T, bool>) {
    *dst = std::byte{static_cast<unsigned char>(value ? 1 : 0)};
  } else {
    auto raw = std::bit_cast<std::array<std::byte, sizeof(T)>>(value);
    if constexpr (std::endian::native == std::endian::big) std::reverse(raw.begin(), raw.end());
    std::memcpy(dst, raw.data(), sizeof(T));
  }
}

/// Loads a little-endian `T` from `src` (a `bool` byte must already be checked to be 0 or 1).
template <BinaryScalar T>
inline T load_le(const std::byte* src) noexcept {
  if constexpr (std::is_same_v<T, bool>) {
    return *src != std::byte{0};
  } else {
    std::array<std::byte, sizeof(T)> raw{};
    std::memcpy(raw.data(), src, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(raw.begin(), raw.end());
    return std::bit_cast<T>(raw);
  }
}

/// True when a contiguous run of `T` in memory has exactly the file's byte layout.
template <BinaryScalar T>
inline constexpr bool bulk_copyable = !std::is_same_v<T, bool> && std::endian::native == std::endian::little;

}  // namespace detail

/// Appends values to a byte buffer in the encoding described in this file's description.
class ByteWriter {
 public:
  /// An empty buffer.
  ByteWriter() = default;

  /// Appends a scalar (`bool`, integer, `float`, `double`) little-endian.
  template <BinaryScalar T>
  ByteWriter& write(T value) {
    const std::size_t at = grow(sizeof(T));
    detail::store_le(bytes_.data() + at, value);
    return *this;
  }

  /// Appends an enum as its underlying integer.
  template <class E>
    requires std::is_enum_v<E>
  ByteWriter& write(E value) {
    return write(static_cast<std::underlying_type_t<E>>(value));
  }

  /// Appends raw bytes, with no length prefix.
  ByteWriter& write_bytes(std::span<const std::byte> data) {
    const std::size_t at = grow(data.size());
    if (!data.empty()) std::memcpy(bytes_.data() + at, data.data(), data.size());
    return *this;
  }

  /// Appends a string: `u64` length, then its bytes.
  ByteWriter& write_string(std::string_view text) {
    write(static_cast<std::uint64_t>(text.size()));
    return write_bytes(std::as_bytes(std::span(text.data(), text.size())));
  }

  /// Appends a dense Eigen matrix or array (or any expression, evaluated first): scalar type code,
  /// `i64` rows, `i64` cols, coefficients in column-major order.
  template <class Derived>
  ByteWriter& write_matrix(const Eigen::DenseBase<Derived>& m) {
    using Scalar = typename Derived::Scalar;
    static_assert(BinaryScalar<Scalar>, "write_matrix: the scalar type must be bool, an integer, float or double");
    if constexpr (std::is_base_of_v<Eigen::PlainObjectBase<Derived>, Derived>) {
      const Derived& plain = m.derived();
      write(detail::scalar_code<Scalar>());
      write(static_cast<std::int64_t>(plain.rows()));
      write(static_cast<std::int64_t>(plain.cols()));
      const std::size_t n = static_cast<std::size_t>(plain.size());
      const bool column_order = !Derived::IsRowMajor || plain.rows() == 1 || plain.cols() == 1;
      if (detail::bulk_copyable<Scalar> && column_order) {
        write_bytes(std::as_bytes(std::span(plain.data(), n)));
      } else {
        const std::size_t at = grow(n * sizeof(Scalar));
        std::byte* dst = bytes_.data() + at;
        for (Eigen::Index c = 0; c < plain.cols(); ++c) {
          for (Eigen::Index r = 0; r < plain.rows(); ++r, dst += sizeof(Scalar)) detail::store_le(dst, plain(r, c));
        }
      }
      return *this;
    } else {
      const typename Derived::PlainObject plain = m.derived();
      return write_matrix(plain);
    }
  }

  /// Appends a vector of scalars: type code, `u64` count, elements.
  template <BinaryScalar T, class Alloc>
  ByteWriter& write_vector(const std::vector<T, Alloc>& values) {
    write(detail::scalar_code<T>());
    write(static_cast<std::uint64_t>(values.size()));
    if constexpr (detail::bulk_copyable<T>) {
      return write_bytes(std::as_bytes(std::span(values.data(), values.size())));
    } else {
      const std::size_t at = grow(values.size() * sizeof(T));
      std::byte* dst = bytes_.data() + at;
      for (const T v : values) {
        detail::store_le(dst, static_cast<T>(v));
        dst += sizeof(T);
      }
      return *this;
    }
  }

  /// Appends the four state words of `rng` (the cached spare normal draw is not part of it).
  ByteWriter& write_rng(const Rng& rng) {
    for (const std::uint64_t w : rng.state()) write(w);
    return *this;
  }

  /// The bytes written so far.
  [[nodiscard]] const Bytes& bytes() const& noexcept { return bytes_; }
  /// Moves the bytes out.
  [[nodiscard]] Bytes take() && noexcept { return std::move(bytes_); }
  /// Number of bytes written so far.
  [[nodiscard]] std::size_t size() const noexcept { return bytes_.size(); }

 private:
  std::size_t grow(std::size_t n) {
    const std::size_t at = bytes_.size();
    bytes_.resize(at + n);
    return at;
  }
  Bytes bytes_;
};

/// Reads values back from bytes written by `ByteWriter`, with bounds checks.
///
/// Every read that runs past the end throws `FormatError("truncated: ...")` naming what was
/// being read, the offset and the bytes left; type and shape mismatches throw `FormatError` too.
/// The reader does not own the bytes: they must outlive it.
class ByteReader {
 public:
  /// Reads from `data`.
  explicit ByteReader(std::span<const std::byte> data) noexcept : data_(data) {}

  /// Reads a scalar; `what` names it in error messages.
  template <BinaryScalar T>
  T read(std::string_view what = "value") {
    const std::byte* p = take(sizeof(T), what);
    if constexpr (std::is_same_v<T, bool>) {
      if (*p != std::byte{0} && *p != std::byte{1}) {
        throw FormatError(concat("corrupt data: ", what, " at offset ", pos_ - 1, " is a bool byte ",
                                 static_cast<unsigned>(*p), ", expected 0 or 1"));
      }
    }
    return detail::load_le<T>(p);
  }

  /// Reads an enum stored as its underlying integer (the value is not range-checked).
  template <class E>
    requires std::is_enum_v<E>
  E read(std::string_view what = "value") {
    return static_cast<E>(read<std::underlying_type_t<E>>(what));
  }

  /// Returns a view of the next `n` raw bytes (valid while the underlying bytes live).
  std::span<const std::byte> read_bytes(std::size_t n, std::string_view what = "bytes") {
    const std::byte* p = take(n, what);
    return {p, n};
  }

  /// Reads a string written by `ByteWriter::write_string`.
  std::string read_string(std::string_view what = "string") {
    const auto n = read<std::uint64_t>(what);
    need(n, what);
    const std::byte* p = take(static_cast<std::size_t>(n), what);
    return std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n));
  }

  /// Reads a matrix into `m`, resizing its dynamic dimensions; throws `FormatError` when the stored
  /// scalar type differs or a fixed dimension disagrees.
  template <class Derived>
  void read_matrix(Eigen::PlainObjectBase<Derived>& m, std::string_view what = "matrix") {
    using Scalar = typename Derived::Scalar;
    static_assert(BinaryScalar<Scalar>, "read_matrix: the scalar type must be bool, an integer, float or double");
    check_code<Scalar>(what);
    const auto rows = read<std::int64_t>(what);
    const auto cols = read<std::int64_t>(what);
    if (rows < 0 || cols < 0) throw FormatError(concat("corrupt data: ", what, " has dimensions ", rows, "x", cols));
    const bool rows_ok = (Derived::RowsAtCompileTime == Eigen::Dynamic || rows == Derived::RowsAtCompileTime) &&
                         (Derived::MaxRowsAtCompileTime == Eigen::Dynamic || rows <= Derived::MaxRowsAtCompileTime);
    const bool cols_ok = (Derived::ColsAtCompileTime == Eigen::Dynamic || cols == Derived::ColsAtCompileTime) &&
                         (Derived::MaxColsAtCompileTime == Eigen::Dynamic || cols <= Derived::MaxColsAtCompileTime);
    if (!rows_ok || !cols_ok) {
      throw FormatError(concat("matrix shape mismatch: ", what, " is ", rows, "x", cols, " in the data, expected ",
                               dim_name(Derived::RowsAtCompileTime), "x", dim_name(Derived::ColsAtCompileTime)));
    }
    const auto r = static_cast<std::uint64_t>(rows);
    const auto c = static_cast<std::uint64_t>(cols);
    if (c != 0 && r > (remaining() / sizeof(Scalar)) / c) {
      throw FormatError(concat("truncated: ", what, " is ", rows, "x", cols, " (", sizeof(Scalar),
                               "-byte scalars) at offset ", pos_, ", only ", remaining(), " bytes left"));
    }
    const std::size_t n = static_cast<std::size_t>(r * c);
    if constexpr (std::is_same_v<Scalar, bool>) check_bools(n, what);
    m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    const std::byte* src = take(n * sizeof(Scalar), what);
    const bool column_order = !Derived::IsRowMajor || rows == 1 || cols == 1;
    if (detail::bulk_copyable<Scalar> && column_order) {
      if (n != 0) std::memcpy(static_cast<void*>(m.data()), src, n * sizeof(Scalar));
    } else {
      for (Eigen::Index j = 0; j < m.cols(); ++j) {
        for (Eigen::Index i = 0; i < m.rows(); ++i, src += sizeof(Scalar)) m(i, j) = detail::load_le<Scalar>(src);
      }
    }
  }

  /// Reads a matrix of type `M` (a plain `Eigen::Matrix` or `Eigen::Array`).
  template <class M>
  M read_matrix(std::string_view what = "matrix") {
    M m;
    read_matrix(m, what);
    return m;
  }

  /// Reads a vector written by `ByteWriter::write_vector`; the element type must match.
  template <BinaryScalar T>
  std::vector<T> read_vector(std::string_view what = "vector") {
    check_code<T>(what);
    const auto n = read<std::uint64_t>(what);
    if (n > remaining() / sizeof(T)) {
      throw FormatError(concat("truncated: ", what, " has ", n, " elements of ", sizeof(T), " bytes at offset ", pos_,
                               ", only ", remaining(), " bytes left"));
    }
    const auto count = static_cast<std::size_t>(n);
    if constexpr (std::is_same_v<T, bool>) check_bools(count, what);
    std::vector<T> out(count);
    const std::byte* src = take(count * sizeof(T), what);
    if constexpr (detail::bulk_copyable<T>) {
      if (count != 0) std::memcpy(out.data(), src, count * sizeof(T));
    } else {
      for (std::size_t i = 0; i < count; ++i) out[i] = detail::load_le<T>(src + i * sizeof(T));
    }
    return out;
  }

  /// Restores `rng` from four state words written by `ByteWriter::write_rng`.
  void read_rng(Rng& rng, std::string_view what = "rng state") {
    std::array<std::uint64_t, 4> s{};
    for (auto& w : s) w = read<std::uint64_t>(what);
    rng.set_state(s);
  }

  /// Reads an `Rng` written by `ByteWriter::write_rng`.
  Rng read_rng(std::string_view what = "rng state") {
    Rng rng;
    read_rng(rng, what);
    return rng;
  }

  /// Offset of the next byte to read.
  [[nodiscard]] std::size_t position() const noexcept { return pos_; }
  /// Bytes not yet read.
  [[nodiscard]] std::size_t remaining() const noexcept { return data_.size() - pos_; }
  /// True when every byte has been read.
  [[nodiscard]] bool at_end() const noexcept { return pos_ == data_.size(); }

  /// Throws `FormatError("trailing bytes: ...")` unless every byte has been read.
  void expect_end(std::string_view what = "the data") const {
    if (!at_end()) throw FormatError(concat("trailing bytes: ", remaining(), " unread bytes after ", what));
  }

 private:
  static std::string dim_name(int d) { return d == Eigen::Dynamic ? std::string("any") : concat(d); }

  void need(std::uint64_t n, std::string_view what) const {
    if (n > remaining()) {
      throw FormatError(concat("truncated: need ", n, " bytes for ", what, " at offset ", pos_, ", only ", remaining(),
                               " left"));
    }
  }

  const std::byte* take(std::size_t n, std::string_view what) {
    need(n, what);
    const std::byte* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }

  template <BinaryScalar T>
  void check_code(std::string_view what) {
    const auto code = read<std::uint8_t>(what);
    if (code != detail::scalar_code<T>()) {
      throw FormatError(concat("type mismatch: ", what, " holds ", detail::scalar_code_name(code), " in the data, expected ",
                               detail::scalar_code_name(detail::scalar_code<T>())));
    }
  }

  void check_bools(std::size_t n, std::string_view what) const {
    need(n, what);
    for (std::size_t i = 0; i < n; ++i) {
      const std::byte b = data_[pos_ + i];
      if (b != std::byte{0} && b != std::byte{1}) {
        throw FormatError(concat("corrupt data: ", what, " element ", i, " is a bool byte ", static_cast<unsigned>(b),
                                 ", expected 0 or 1"));
      }
    }
  }

  std::span<const std::byte> data_;
  std::size_t pos_ = 0;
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

/// The 8-byte magic that starts every armxfer container: `\x89ARMXFER`.
inline constexpr std::array<std::byte, 8> container_magic = {std::byte{0x89}, std::byte{'A'}, std::byte{'R'},
                                                             std::byte{'M'},  std::byte{'X'}, std::byte{'F'},
                                                             std::byte{'E'},  std::byte{'R'}};

/// The container format version this build writes and reads.
inline constexpr std::uint32_t container_format_version = 1;

/// Longest kind or shape tag a container accepts, in bytes.
inline constexpr std::size_t container_max_tag_size = 4096;

/// What a container's header says.
struct ContainerHeader {
  std::uint32_t version = 0;      ///< Format version.
  std::string kind;               ///< What the file holds, e.g. `ppo-checkpoint`.
  std::string shape_tag;          ///< The compile-time shapes it was written for.
  std::uint64_t payload_size = 0; ///< Payload length in bytes.
};

/// A fully checked container: its header and a view of its payload inside the file's bytes.
struct ContainerView {
  ContainerHeader header;               ///< The header.
  std::span<const std::byte> payload;   ///< The payload, a view into the decoded bytes.
};

/// The bytes of a container holding `payload` (layout in this file's description). Throws
/// `std::invalid_argument` when `kind` or `shape_tag` is longer than `container_max_tag_size`.
inline Bytes encode_container(std::string_view kind, std::string_view shape_tag, std::span<const std::byte> payload) {
  require(kind.size() <= container_max_tag_size, "container kind", kind, "too long");
  require(shape_tag.size() <= container_max_tag_size, "container shape tag", shape_tag, "too long");
  ByteWriter w;
  w.write_bytes(container_magic);
  w.write(container_format_version);
  w.write_string(kind);
  w.write_string(shape_tag);
  w.write(static_cast<std::uint64_t>(payload.size()));
  w.write_bytes(payload);
  w.write(crc32(w.bytes()));
  return std::move(w).take();
}

/// Checks a container's structure and checksum (not its kind or shape) and returns its header and
/// payload. `source` (a file name) starts every error message. Throws `FormatError` naming the
/// failed check: bad magic, format version, truncated (inside the header or the payload),
/// trailing bytes, checksum mismatch.
inline ContainerView decode_container_any(std::span<const std::byte> file, std::string_view source = "buffer") {
  auto fail = [&](const std::string& why) -> FormatError { return FormatError(concat(source, ": ", why)); };
  const std::size_t m = std::min(file.size(), container_magic.size());
  if (!std::equal(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(m), container_magic.begin())) {
    throw fail("not an armxfer file (bad magic)");
  }
  if (file.size() < container_magic.size()) {
    throw fail(concat("truncated: file has ", file.size(), " bytes, inside the ", container_magic.size(), "-byte magic"));
  }
  ByteReader r(file.subspan(container_magic.size()));
  ContainerView view;
  // Reader errors ("truncated: ...") get the source and the file size added.
  auto guarded = [&](auto read) {
    try {
      return read();
    } catch (const FormatError& e) {
      throw fail(concat(e.what(), " (file has ", file.size(), " bytes)"));
    }
  };
  view.header.version = guarded([&] { return r.read<std::uint32_t>("the format version in the header"); });
  if (view.header.version != container_format_version) {
    throw fail(concat("format version ", view.header.version, ", this build reads ", container_format_version));
  }
  for (auto* field : {&view.header.kind, &view.header.shape_tag}) {
    const char* what = field == &view.header.kind ? "the kind in the header" : "the shape tag in the header";
    const auto len = guarded([&] { return r.read<std::uint64_t>(what); });
    if (len > container_max_tag_size) {
      throw fail(concat("corrupt header: ", what, " is ", len, " bytes long, limit ", container_max_tag_size));
    }
    const auto bytes = guarded([&] { return r.read_bytes(static_cast<std::size_t>(len), what); });
    field->assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  view.header.payload_size = guarded([&] { return r.read<std::uint64_t>("the payload length in the header"); });
  const std::size_t header_size = container_magic.size() + r.position();
  const std::uint64_t after_header = r.remaining();
  const std::uint64_t n = view.header.payload_size;
  if (n > after_header || after_header - n < sizeof(std::uint32_t)) {
    throw fail(concat("truncated: header says ", n, " payload bytes, file has ", after_header,
                      " bytes after the header (payload plus a 4-byte checksum needs ",
                      n > ~std::uint64_t{0} - 4 ? n : n + 4, ")"));
  }
  if (after_header - n > sizeof(std::uint32_t)) {
    throw fail(concat("trailing bytes: file has ", after_header - n - sizeof(std::uint32_t),
                      " bytes after the checksum"));
  }
  view.payload = r.read_bytes(static_cast<std::size_t>(n));
  const std::uint32_t stored = r.read<std::uint32_t>("checksum");
  const std::uint32_t actual = crc32(file.first(header_size + static_cast<std::size_t>(n)));
  if (stored != actual) throw fail("checksum mismatch: file is corrupt");
  return view;
}

/// Checks a container completely and returns a copy of its payload: structure and checksum as
/// `decode_container_any`, then `kind` (`"kind is A, expected B"`) and `shape_tag`
/// (`"shape mismatch: file was written for <tag>, expected <tag>"`).
inline Bytes decode_container(std::span<const std::byte> file, std::string_view kind, std::string_view shape_tag,
                              std::string_view source = "buffer") {
  const ContainerView view = decode_container_any(file, source);
  if (view.header.kind != kind) {
    throw FormatError(concat(source, ": kind is ", view.header.kind, ", expected ", kind));
  }
  if (view.header.shape_tag != shape_tag) {
    throw FormatError(concat(source, ": shape mismatch: file was written for \"", view.header.shape_tag,
                             "\", expected \"", shape_tag, "\""));
  }
  return Bytes(view.payload.begin(), view.payload.end());
}

/// Writes a container holding `payload` to `path` atomically (see `write_file_atomic`).
inline void save_container(const std::filesystem::path& path, std::string_view kind, std::string_view shape_tag,
                           std::span<const std::byte> payload) {
  write_file_atomic(path, encode_container(kind, shape_tag, payload));
}

/// Reads the container at `path`, checks it (see `decode_container`) and returns its payload.
/// Throws `IoError` when the file cannot be read and `FormatError` when it is refused.
inline Bytes load_container(const std::filesystem::path& path, std::string_view kind, std::string_view shape_tag) {
  return decode_container(read_file_bytes(path), kind, shape_tag, path.string());
}

/// The header of the container at `path`, whatever its kind and shape tag; the whole file is
/// checked (magic, version, length, checksum) as `decode_container_any` does.
inline ContainerHeader peek_container_header(const std::filesystem::path& path) {
  const Bytes file = read_file_bytes(path);
  return decode_container_any(file, path.string()).header;
}

}  // namespace armxfer
