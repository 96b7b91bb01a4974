#pragma once
/// @file
/// @brief The versioned, checksummed armxfer container: `encode_container`, `decode_container_any`,
/// `decode_container`, `save_container`, `load_container`, `peek_container_header`, and
/// `ContainerHeader` / `ContainerView`.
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
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "armxfer/core/error.hpp"
#include "armxfer/io/binary/bytes.hpp"
#include "armxfer/io/binary/files.hpp"
#include "armxfer/io/checksum.hpp"

namespace armxfer {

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
