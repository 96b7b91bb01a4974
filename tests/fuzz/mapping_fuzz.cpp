// Fuzz target: the learned mapping's loader (Mapping::load), on the payload of a valid container,
// then one inference through whatever it loaded.
#include "fuzz_support.hpp"
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armxfer;
  using namespace armxfer::fuzz;
  const auto& path = container_file(FuzzMapping::file_kind, FuzzMapping::shape_tag(), bytes(data, size));
  expect_refusal_or_success([&] {
    const FuzzMapping m = FuzzMapping::load(path);
    static_cast<void>(m.map_action(Vector<float, 2>(0.5f, -0.5f), Vector<float, 3>(0.1f, 0.2f, 0.3f)));
  });
  return 0;
}
