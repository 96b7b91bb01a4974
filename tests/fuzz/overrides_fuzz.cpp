// Fuzz target: `--set KEY=VALUE` parsing (apply_overrides), one override per input line, on the
// study's, PPO's and the mapping's settings, each then validated as the program does.
#include "fuzz_support.hpp"
#include "study_config.hpp"

#include <armxfer/core/reflect.hpp>
#include <armxfer/rl/ppo_config.hpp>
#include <armxfer/transfer/mapping/config.hpp>

#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armxfer;
  const std::string_view text = fuzz::text(data, size);
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos <= text.size();) {
    const std::size_t nl = std::min(text.find('\n', pos), text.size());
    lines.emplace_back(text.substr(pos, nl - pos));
    pos = nl + 1;
  }
  fuzz::expect_refusal_or_success([&] {
    study::StudyConfig c;
    apply_overrides(c, "study", lines);
    c.validate();
  });
  fuzz::expect_refusal_or_success([&] {
    PPOConfig c;
    apply_overrides(c, "ppo", lines);
    c.validate();
  });
  fuzz::expect_refusal_or_success([&] {
    MappingConfig c;
    apply_overrides(c, "mapping", lines);
    c.validate();
  });
  return 0;
}
