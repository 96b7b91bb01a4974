// A downstream program: PPO on a 5-joint Push arm, then its policy driving a 3-joint arm through
// a Mapping fitted on aligned scripted Reach episodes. scripts/compile_downstream.sh times its
// compilation. Usage: downstream_5_3 [ppo_steps] (default 65536: a smoke run, not a trained policy).
#include <armxfer/armxfer.hpp>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  using namespace armxfer;
  using Arm5 = PlanarArm<5>;
  using Arm3 = PlanarArm<3>;
  using Push5 = Env<Arm5, Task<Push>>;
  PPOConfig cfg;
  cfg.total_timesteps = argc > 1 ? std::atoll(argv[1]) : 65'536;
  PPO<GaussianPolicy<Mlp<Push5::obs_dim, 64, 64, Push5::act_dim>>> ppo(cfg);
  VecEnv<Push5> env(cfg.num_envs);
  ppo.learn(env);

  ScriptedReach<Arm5> reach5;
  ScriptedReach<Arm3> reach3;
  const auto data = record_aligned(reach5, reach3, Env<Arm5, Task<Reach>>{}, Env<Arm3, Task<Reach>>{}, 50, 1);
  MappingConfig mcfg;
  mcfg.w_kinematic = 100;  // the end effectors must agree: the kinematic variant of the study
  mcfg.kinematic_samples = 1024;
  Mapping<Arm5, Arm3> map(Arm5::uniform(), Arm3::uniform(), mcfg);
  const MappingReport fit = map.fit(data, align(data, Alignment::time), mcfg);

  using Push3 = Env<Arm3, Task<Push>>;
  const auto own = evaluate(ppo.policy(), Push5{}, 50, 12345);
  const auto moved = evaluate(make_transferred<Push3>(ppo.policy(), map), Push3{}, 50, 12345);
  std::printf("5-DoF Push after %lld steps: success %.3f; through Mapping<5, 3> (end-effector error %.4f): %.3f\n",
              static_cast<long long>(ppo.total_steps()), own.success_rate, fit.validation.ee_error_mean,
              moved.success_rate);
}
