#pragma once
// The armxfer command-line program: shared argument structs and the per-arm command templates.
// Each arm size is instantiated in its own translation unit (arm_N.cpp) to keep builds parallel.
#include "arm_lengths.hpp"

#include <armxfer/core/reflect.hpp>
#include <armxfer/env/render.hpp>
#include <armxfer/io/json.hpp>
#include <armxfer/rl/checkpoint.hpp>
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/train.hpp>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace armxfer::cli {

/// Arguments shared by the commands (unused ones are ignored by each command).
struct Args {
  int arm = 2;
  std::string task = "reach";
  std::int64_t steps = 0;  // 0: the config's total_timesteps
  std::uint64_t seed = 1;
  std::filesystem::path out = "results/train";
  std::filesystem::path checkpoint;
  std::vector<std::string> overrides;  // --set ppo.x=..., task.y=...
  std::int64_t eval_every = 100'000;
  int episodes = 200;
  std::uint64_t eval_seed = 12345;
  bool quiet = false;
};

/// The policy and critic every CLI run uses: 64x64 tanh networks.
template <int N, class TaskT>
struct Types {
  using E = Env<PlanarArm<N>, TaskT>;
  using Policy = GaussianPolicy<Mlp<E::obs_dim, 64, 64, E::act_dim>>;
  using Critic = BasicMlp<float, Tanh, E::obs_dim, 64, 64, 1>;
};

inline void check_overrides(const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    const auto [key, value] = split_override(o);
    if (key != "arm.lengths" && key.rfind("ppo.", 0) != 0 && key.rfind("task.", 0) != 0)
      throw std::invalid_argument(concat("--set ", o, ": key must start with ppo. or task., or be arm.lengths"));
  }
}

/// The fields of an evaluation, into an open JSON object (the eval.json files of train and study).
inline JsonWriter& write_eval_fields(JsonWriter& w, const EvalStats& s) {
  return w.field("episodes", s.episodes)
      .field("success_rate", s.success_rate)
      .field("mean_return", s.mean_return)
      .field("mean_final_distance", s.mean_final_distance)
      .field("mean_length", s.mean_length);
}

inline void write_eval_json(const std::filesystem::path& path, const EvalStats& s, std::int64_t timesteps) {
  JsonWriter w(2);
  w.begin_object().field("timesteps", timesteps);
  write_eval_fields(w, s).end_object();
  w.save(path);
}

template <int N, class TaskT>
int train(const Args& a) {
  using T = Types<N, TaskT>;
  check_overrides(a.overrides);
  PPOConfig cfg;
  cfg.seed = a.seed;
  typename TaskT::Params params;
  apply_overrides(cfg, "ppo", a.overrides);
  apply_overrides(params, "task", a.overrides);
  if (a.steps > 0) cfg.total_timesteps = a.steps;
  cfg.validate();
  const TaskT task(params);
  const PlanarArm<N> arm = arm_from_overrides<N>("arm.lengths", a.overrides);
  std::filesystem::create_directories(a.out);
  {
    JsonWriter w(2);
    w.begin_object().field("arm", N).field("lengths", arm_lengths_text(arm)).field("task", std::string(TaskT::name))
        .key("ppo").value(cfg).key("task_params").value(params).end_object();
    w.save(a.out / "config.json");
  }
  PPO<typename T::Policy, typename T::Critic> ppo(cfg);
  VecEnv<typename T::E> env(cfg.num_envs, arm, task);
  TrainOptions opt;
  opt.eval_every = a.eval_every;
  opt.eval_episodes = a.episodes;
  opt.eval_seed = a.eval_seed;
  opt.out_dir = a.out;
  opt.progress = !a.quiet;
  const auto t0 = std::chrono::steady_clock::now();
  const auto curve = train_ppo(ppo, env, opt);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& last = curve.back();
  write_eval_json(a.out / "eval.json", last.eval, last.timesteps);
  std::cout << "arm=" << N << " task=" << TaskT::name << " steps=" << last.timesteps << " success=" << last.eval.success_rate
            << " return=" << last.eval.mean_return << " final_distance=" << last.eval.mean_final_distance
            << " wall_s=" << wall << " -> " << a.out.string() << "\n";
  return 0;
}

template <int N, class TaskT>
int eval(const Args& a) {
  using T = Types<N, TaskT>;
  auto ck = load_checkpoint<typename T::Policy, typename T::Critic, typename T::E>(a.checkpoint);
  const typename T::E env(ck.env.arm(), ck.env.task());
  const EvalStats s = evaluate(ck.ppo.policy(), env, a.episodes, a.eval_seed);
  JsonWriter w(2);
  w.begin_object()
      .field("checkpoint", a.checkpoint.string())
      .field("timesteps", ck.ppo.total_steps())
      .field("episodes", s.episodes)
      .field("success_rate", s.success_rate)
      .field("mean_return", s.mean_return)
      .field("mean_final_distance", s.mean_final_distance)
      .field("mean_length", s.mean_length);
  std::vector<int> failed;  // episode k ran from seed VecEnv::episode_seed(eval_seed, k, 0)
  for (std::size_t k = 0; k < s.successes.size(); ++k)
    if (!s.successes[k]) failed.push_back(int(k));
  w.field("failed_episodes", failed).end_object();
  std::cout << w.str() << "\n";
  return 0;
}

template <int N, class TaskT>
int render(const Args& a) {
  using T = Types<N, TaskT>;
  auto ck = load_checkpoint<typename T::Policy, typename T::Critic, typename T::E>(a.checkpoint);
  typename T::E env(ck.env.arm(), ck.env.task());
  EpisodeRecorder rec;
  auto obs = env.reset(a.eval_seed);
  rec.record(env);
  for (;;) {
    const auto r = env.step(ck.ppo.policy().act(obs));
    rec.record(env);
    obs = r.observation;
    if (r.terminated || r.truncated) break;
  }
  std::filesystem::path out = a.out;
  if (out.extension() != ".svg") {
    std::filesystem::create_directories(out);
    out /= "episode.svg";
  }
  save_svg(out, rec.animated_svg());
  auto strip = out;
  strip.replace_extension(".strip.svg");
  save_svg(strip, rec.strip_svg());
  std::cout << "wrote " << out.string() << " and " << strip.string() << " (" << rec.frames().size() << " frames)\n";
  return 0;
}

/// Runs command `cmd` ("train", "eval", "render") for an N-joint arm.
template <int N>
int run_for_arm(const std::string& cmd, const Args& a) {
  const bool reach = a.task == "reach";
  if (!reach && a.task != "push") throw std::invalid_argument(concat("--task ", a.task, ": must be reach or push"));
  if (cmd == "train") return reach ? train<N, Task<Reach>>(a) : train<N, Task<Push>>(a);
  if (cmd == "eval") return reach ? eval<N, Task<Reach>>(a) : eval<N, Task<Push>>(a);
  if (cmd == "render") return reach ? render<N, Task<Reach>>(a) : render<N, Task<Push>>(a);
  throw std::invalid_argument(concat("unknown command ", cmd));
}

int run_arm2(const std::string&, const Args&);
int run_arm3(const std::string&, const Args&);
int run_arm4(const std::string&, const Args&);
int run_arm5(const std::string&, const Args&);
int run_arm6(const std::string&, const Args&);
int run_arm7(const std::string&, const Args&);

}  // namespace armxfer::cli
