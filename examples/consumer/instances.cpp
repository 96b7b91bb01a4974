// A downstream program on armxfer::instances: the default 5-joint Push policy evaluated on its own
// arm and through a Mapping<5, 3>, with every template it runs compiled in the library.
#include <armxfer/armxfer.hpp>

#include <cstdio>

int main() {
  using namespace armxfer;
  const auto policy = instances::PPOOf<5, Push>::fresh_policy(PPOConfig{});
  const auto own = evaluate(policy, instances::EnvOf<5, Push>{}, 4, 1);
  const instances::MappingOf<5, 3> map;
  const auto moved = evaluate(make_transferred<instances::EnvOf<3, Push>>(policy, map), instances::EnvOf<3, Push>{}, 4, 1);
  std::printf("armxfer consumer_instances: %d episodes on 5 joints, %d through Mapping<5, 3>\n", own.episodes,
              moved.episodes);
  return own.episodes == 4 && moved.episodes == 4 ? 0 : 1;
}
