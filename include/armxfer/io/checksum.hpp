#pragma once
/// @file
/// @brief Checksums over bytes: CRC-32 (IEEE 802.3, as zlib and PNG) and 64-bit FNV-1a.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace armxfer {

namespace detail {

/// The 256-entry CRC-32 table for the reflected IEEE polynomial 0xEDB88320, built at compile time.
inline constexpr std::array<std::uint32_t, 256> crc32_table = [] {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table[n] = c;
  }
  return table;
}();

}  // namespace detail

/// Incremental CRC-32 (IEEE): `Crc32 c; c.update(a); c.update(b); c.value()` equals
/// `crc32(a + b)`. `crc32("123456789") == 0xCBF43926`.
class Crc32 {
 public:
  /// Feeds `bytes` into the checksum.
  constexpr Crc32& update(std::span<const std::byte> bytes) noexcept {
    for (const std::byte b : bytes) {
      state_ = detail::crc32_table[(state_ ^ static_cast<std::uint32_t>(b)) & 0xFFu] ^ (state_ >> 8);
    }
    return *this;
  }
  /// Feeds the characters of `text` into the checksum.
  constexpr Crc32& update(std::string_view text) noexcept {
    for (const char ch : text) {
      state_ = detail::crc32_table[(state_ ^ static_cast<unsigned char>(ch)) & 0xFFu] ^ (state_ >> 8);
    }
    return *this;
  }
  /// The checksum of everything fed so far.
  [[nodiscard]] constexpr std::uint32_t value() const noexcept { return state_ ^ 0xFFFFFFFFu; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

/// CRC-32 (IEEE) of `bytes`.
constexpr std::uint32_t crc32(std::span<const std::byte> bytes) noexcept { return Crc32{}.update(bytes).value(); }

/// CRC-32 (IEEE) of the characters of `text`.
constexpr std::uint32_t crc32(std::string_view text) noexcept { return Crc32{}.update(text).value(); }

/// 64-bit FNV-1a of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
constexpr std::uint64_t fnv1a64(std::span<const std::byte> bytes) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const std::byte b : bytes) {
    h ^= static_cast<std::uint64_t>(b);
    h *= 0x100000001b3ull;
  }
  return h;
}

/// 64-bit FNV-1a of the characters of `text`.
constexpr std::uint64_t fnv1a64(std::string_view text) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char ch : text) {
    h ^= static_cast<unsigned char>(ch);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace armxfer
