// Fuzz target: the PPO checkpoint loader (load_checkpoint), on the payload of a valid container.
#include "fuzz_support.hpp"
#include "fuzz_targets.hpp"

#include <armxfer/rl/checkpoint.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armxfer;
  using namespace armxfer::fuzz;
  const auto& path = container_file(ppo_checkpoint_kind,
                                    checkpoint_shape_tag<CheckpointPolicy, CheckpointCritic, CheckpointEnv>(),
                                    bytes(data, size));
  expect_refusal_or_success([&] {
    auto loaded = load_checkpoint<CheckpointPolicy, CheckpointCritic, CheckpointEnv>(path);
    static_cast<void>(loaded);
  });
  return 0;
}
