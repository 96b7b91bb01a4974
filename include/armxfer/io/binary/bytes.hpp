#pragma once
/// @file
/// @brief The byte encoding of armxfer's binary files: `Bytes`, `BinaryScalar`, `ByteWriter`
/// (appends values to a byte buffer) and `ByteReader` (reads them back with bounds, type and shape
/// checks, throwing `FormatError`).
///
/// ## Byte encoding (`ByteWriter` / `ByteReader`)
/// All multi-byte values are little-endian whatever the host. Scalars are written as their bytes
/// (`bool` as one byte 0 or 1). A string is a `u64` length then its bytes. A dense Eigen matrix or
/// array is a one-byte scalar type code, `i64` rows, `i64` cols, then the coefficients in
/// column-major order (whatever the object's storage order). A `std::vector` of scalars is the
/// type code, a `u64` count, then the elements. An `Rng` is its four `u64` state words.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/core/random.hpp"

namespace armxfer {

/// A growable byte buffer.
using Bytes = std::vector<std::byte>;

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

}  // namespace armxfer
