// A learned mapping's errors where a transferred policy actually drives the target arm.
//
//   mapping_shift --mapping FILE --reach-policy FILE --push-policy FILE [--episodes K] [--eval-seed S]
//
// FILE arguments are a 2 -> 3 DoF `Mapping` (`mapping.bin` of a study's `map-*` stage) and the
// 2-DoF PPO checkpoints of source Reach and source Push (`checkpoint.bin` of `reach-src-*` and
// `push-src-*`). The mapping is fitted on aligned Reach pairs and its validation errors are
// measured there; this program runs the zero-shot transferred policy `T_a(pi(T_s(s)))` on the
// 3-DoF Reach and Push environments (K seeded episodes each, default 100, seeds from S, default
// 12345, the study's evaluation episodes) and measures, at every visited step, the same two
// kinematic errors (`MappingErrors`, units of the reach):
//   T_s end-effector error       |FK_s(pi T_s(q')) / R_s - FK_d(pi q') / R_d|
//   T_a displacement error        |J_d(pi q') T_a(a, q') / R_d - J_s(pi T_s(q')) a / R_s|
// with q' the target joints (q / pi) and a the policy's source action. It prints the mean and
// 90th percentile of each, and the success rate and mean return (the same as `armxfer
// transfer-eval`'s on the same episodes), per task.
#include <armxfer/armxfer.hpp>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace {

using namespace armxfer;
using Src = PlanarArm<2>;
using Dst = PlanarArm<3>;
using Map = Mapping<Src, Dst>;

template <class TaskT>
struct Types {
  using SrcEnv = Env<Src, TaskT>;
  using DstEnv = Env<Dst, TaskT>;
  using Policy = GaussianPolicy<Mlp<SrcEnv::obs_dim, 64, 64, SrcEnv::act_dim>>;
  using Critic = BasicMlp<float, Tanh, SrcEnv::obs_dim, 64, 64, 1>;
};

/// The library's quantile (type 7, as the bootstrap intervals use) of unsorted `v`.
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return detail::sorted_quantile(v, p);
}

template <class TaskT>
void measure(const char* name, const Map& map, const std::filesystem::path& checkpoint, int episodes,
             std::uint64_t eval_seed) {
  using T = Types<TaskT>;
  const auto ck = load_checkpoint<typename T::Policy, typename T::Critic, typename T::SrcEnv>(checkpoint);
  const typename T::Policy policy = ck.ppo.policy();
  const Transferred<typename T::Policy, Map> transferred(policy, map);
  const Src src = Src::uniform();
  const Dst dst = Dst::uniform();
  const float pi = pi_v<float>, inv_rs = 1.0f / src.reach(), inv_rd = 1.0f / dst.reach();
  std::vector<double> ee, disp;
  int successes = 0;
  double total_return = 0;
  typename T::DstEnv env;
  for (int k = 0; k < episodes; ++k) {
    auto obs = env.reset(VecEnv<typename T::DstEnv>::episode_seed(eval_seed, k, 0));  // evaluate()'s episodes
    for (;;) {
      const Vector<float, 3> qd = obs.template head<3>();
      const auto so = transferred.source_observation(obs);
      const Vector<float, 2> qs = so.template head<2>();
      const Vector<float, 2> a = policy.act(so);
      // Mapping::map_action already scales into the box, so this is what Transferred::act and
      // evaluate() step.
      const Vector<float, 3> ad = map.map_action(a, qd);
      ee.push_back((src.end_effector(qs * pi) * inv_rs - dst.end_effector(qd * pi) * inv_rd).norm());
      disp.push_back((dst.jacobian(qd * pi) * ad * inv_rd - src.jacobian(qs * pi) * a * inv_rs).norm());
      const auto r = env.step(ad);
      obs = r.observation;
      total_return += r.reward;
      if (r.terminated || r.truncated) {
        successes += r.terminated ? 1 : 0;
        break;
      }
    }
  }
  const double ee_sum = std::accumulate(ee.begin(), ee.end(), 0.0);
  const double disp_sum = std::accumulate(disp.begin(), disp.end(), 0.0);
  std::printf("%-5s  %3d episodes  %6zu steps  success %.3f  return %.4f  T_s ee error mean %.4f p90 %.4f  "
              "T_a displacement error mean %.4f p90 %.4f\n",
              name, episodes, ee.size(), double(successes) / episodes, total_return / episodes, ee_sum / double(ee.size()),
              percentile(ee, 0.9), disp_sum / double(disp.size()), percentile(disp, 0.9));
}

/// `text` as a whole number, or nullopt when it is not one (or has trailing characters).
template <class Int>
std::optional<Int> parse_whole(std::string_view text) {
  Int v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

/// Reports a bad option value (naming both) and returns the usage exit status.
int bad_value(const char* option, const char* value, const char* expected) {
  std::fprintf(stderr, "mapping_shift: %s '%s' is not %s\n", option, value, expected);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path mapping, reach_policy, push_policy;
  int episodes = 100;
  std::uint64_t eval_seed = 12345;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "mapping_shift: %s needs a value\n", argv[i]);
      return 2;
    }
    const char* v = argv[++i];
    if (a == "--mapping") mapping = v;
    else if (a == "--reach-policy") reach_policy = v;
    else if (a == "--push-policy") push_policy = v;
    else if (a == "--episodes") {
      const auto e = parse_whole<int>(v);
      if (!e || *e < 1) return bad_value(argv[i - 1], v, "a positive integer");
      episodes = *e;
    } else if (a == "--eval-seed") {
      const auto seed = parse_whole<std::uint64_t>(v);
      if (!seed) return bad_value(argv[i - 1], v, "a non-negative integer");
      eval_seed = *seed;
    } else {
      std::fprintf(stderr, "mapping_shift: unknown argument %s\n", argv[i - 1]);
      return 2;
    }
  }
  if (mapping.empty() || reach_policy.empty() || push_policy.empty()) {
    std::fprintf(stderr,
                 "usage: mapping_shift --mapping FILE --reach-policy FILE --push-policy FILE [--episodes K] "
                 "[--eval-seed S]\n");
    return 2;
  }
  try {
    const Map map = Map::load(mapping);
    measure<Task<Reach>>("reach", map, reach_policy, episodes, eval_seed);
    measure<Task<Push>>("push", map, push_policy, episodes, eval_seed);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mapping_shift: %s\n", e.what());
    return 1;
  }
}
