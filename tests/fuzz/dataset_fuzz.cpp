// Fuzz target: the aligned dataset loader (load_dataset), on the payload of a valid container.
#include "fuzz_support.hpp"

#include <armxfer/transfer/aligned.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armxfer;
  const auto& path = fuzz::container_file(aligned_dataset_kind, dataset_shape_tag<2, 3>(), fuzz::bytes(data, size));
  fuzz::expect_refusal_or_success([&] {
    const AlignedDataset<2, 3> d = load_dataset<2, 3>(path);
    static_cast<void>(d);
  });
  return 0;
}
