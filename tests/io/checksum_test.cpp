// Tests for armxfer/io/checksum.hpp against published check values.
#include <armxfer/io/checksum.hpp>

#include <catch2/catch.hpp>

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

namespace {
std::span<const std::byte> bytes_of(std::string_view s) { return std::as_bytes(std::span(s.data(), s.size())); }
}  // namespace

TEST_CASE("checksum: CRC-32 check values", "[checksum]") {
  STATIC_REQUIRE(armxfer::crc32("123456789") == 0xCBF43926u);  // usable at compile time
  CHECK(armxfer::crc32("") == 0x00000000u);
  CHECK(armxfer::crc32("a") == 0xE8B7BE43u);
  CHECK(armxfer::crc32("The quick brown fox jumps over the lazy dog") == 0x414FA339u);
  CHECK(armxfer::crc32(bytes_of("123456789")) == 0xCBF43926u);
  CHECK(armxfer::detail::crc32_table[1] == 0x77073096u);
  CHECK(armxfer::detail::crc32_table[255] == 0x2D02EF8Du);
}

TEST_CASE("checksum: CRC-32 incremental equals one shot, and sees every bit flip", "[checksum]") {
  const std::string_view text = "The quick brown fox jumps over the lazy dog";
  armxfer::Crc32 c;
  c.update(text.substr(0, 10)).update(bytes_of(text.substr(10, 7))).update(text.substr(17));
  CHECK(c.value() == armxfer::crc32(text));

  std::vector<std::byte> buf(64);
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = std::byte(i * 37 + 11);
  const auto base = armxfer::crc32(buf);
  for (std::size_t i = 0; i < buf.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      auto copy = buf;
      copy[i] ^= std::byte(1u << bit);
      CHECK(armxfer::crc32(copy) != base);
    }
  }
}

TEST_CASE("checksum: FNV-1a 64 check values", "[checksum]") {
  STATIC_REQUIRE(armxfer::fnv1a64("") == 0xcbf29ce484222325ull);
  CHECK(armxfer::fnv1a64("a") == 0xaf63dc4c8601ec8cull);
  CHECK(armxfer::fnv1a64("foobar") == 0x85944171f73967e8ull);
  CHECK(armxfer::fnv1a64(bytes_of("foobar")) == 0x85944171f73967e8ull);
}
