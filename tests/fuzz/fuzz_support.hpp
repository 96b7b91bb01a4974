#pragma once
// Shared by the fuzz targets: a loader may refuse its input only with the errors its contract
// names (FormatError, IoError, std::invalid_argument); anything else escapes and is a finding,
// as are sanitizer reports, leaks and allocations past libFuzzer's -rss_limit_mb.
#include <armxfer/core/error.hpp>
#include <armxfer/io/binary.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unistd.h>

namespace armxfer::fuzz {

/// The input as bytes.
inline std::span<const std::byte> bytes(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const std::byte*>(data), size};
}

/// The input as text.
inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Runs `f`, accepting the refusals a loader's contract allows.
template <class F>
void expect_refusal_or_success(F&& f) {
  try {
    f();
  } catch (const FormatError&) {
  } catch (const IoError&) {
  } catch (const std::invalid_argument&) {
  }
}

/// A file of this process (in /dev/shm when it exists), rewritten for every input.
inline const std::filesystem::path& scratch_file() {
  static const std::filesystem::path p = [] {
    const std::filesystem::path dir = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    return dir / ("armxfer-fuzz-" + std::to_string(::getpid()) + ".bin");
  }();
  return p;
}

/// Writes `payload` as a valid container of `kind` and `shape_tag` (so that the checksum passes and
/// the payload parser is what is fuzzed) and returns its path.
inline const std::filesystem::path& container_file(std::string_view kind, std::string_view shape_tag,
                                                   std::span<const std::byte> payload) {
  const Bytes file = encode_container(kind, shape_tag, payload);
  write_file_atomic(scratch_file(), std::span<const std::byte>(file.data(), file.size()));
  return scratch_file();
}

}  // namespace armxfer::fuzz
