// Fuzz target: the JSON reader (parse_json) and the JSON config loader (from_json into the PPO and
// mapping settings), then writing back what was read.
#include "fuzz_support.hpp"

#include <armxfer/io/json.hpp>
#include <armxfer/rl/ppo_config.hpp>
#include <armxfer/transfer/mapping/config.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armxfer;
  const std::string_view text = fuzz::text(data, size);
  fuzz::expect_refusal_or_success([&] {
    const JsonValue v = parse_json(text);
    JsonWriter w;
    w.value(v);
    static_cast<void>(w.str());
  });
  fuzz::expect_refusal_or_success([&] {
    PPOConfig c;
    from_json(text, c);
    static_cast<void>(to_json(c));
  });
  fuzz::expect_refusal_or_success([&] {
    MappingConfig c;
    from_json(text, c);
    c.validate();
  });
  return 0;
}
