// Helpers shared by the transfer tests.
#pragma once
#include <armxfer/core/concepts.hpp>
#include <armxfer/env/vec_env.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>

namespace transfer_test {

// Success statistics of K episodes.
struct Outcome {
  int episodes = 0;
  int successes = 0;
  double mean_length = 0;
  [[nodiscard]] double rate() const { return episodes ? double(successes) / episodes : 0.0; }
};

// Runs K episodes one after the other with the seeds `evaluate` uses (episode k:
// VecEnv<E>::episode_seed(seed, k, 0)), resetting the policy before each when it has reset().
// `evaluate` itself needs a const act() and interleaves the K episodes step by step, which a
// stateful controller (ScriptedReach/ScriptedPush and their Transferred wrappers) cannot follow.
template <class P, class E>
  requires armxfer::PolicyFor<P, E>
Outcome run_sequential(P& policy, E env, int episodes, std::uint64_t seed) {
  Outcome out;
  out.episodes = episodes;
  long steps = 0;
  for (int k = 0; k < episodes; ++k) {
    auto obs = env.reset(armxfer::VecEnv<E>::episode_seed(seed, k, 0));
    if constexpr (requires { policy.reset(); }) policy.reset();
    for (;;) {
      const auto r = env.step(policy.act(obs));
      obs = r.observation;
      if (r.terminated || r.truncated) {
        out.successes += r.terminated;
        break;
      }
    }
    steps += env.steps();
  }
  out.mean_length = double(steps) / episodes;
  return out;
}

// A unique temporary directory, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    static std::atomic<unsigned> counter{0};
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = std::filesystem::temp_directory_path() / ("armxfer-transfer-test-" + std::to_string(::getpid()) + "-" +
                                                      std::to_string(counter++) + "-" + std::to_string(now));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace transfer_test
