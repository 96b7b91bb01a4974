// Fuzz target: the container header (magic, version, kind, shape tag, lengths, checksum) of every
// armxfer binary file, on raw bytes.
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  armxfer::fuzz::expect_refusal_or_success([&] {
    const armxfer::ContainerView v = armxfer::decode_container_any(armxfer::fuzz::bytes(data, size));
    static_cast<void>(v);
  });
  return 0;
}
