#pragma once
/// @file
/// @brief PPO checkpoints: versioned, shape-tagged, checksummed, atomically written files.
///
/// A checkpoint holds the PPO configuration, the task parameters, the arm's link lengths, the whole
/// training state (policy, normaliser, critic, Adam moments, random streams, counters) and the
/// `VecEnv` state, so `resume` continues bit-identically to an uninterrupted run. Its shape tag
/// names the arm, task and network sizes; loading it for another arm or task is refused with a
/// message that says which.
#include <armxfer/core/reflect.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/io/binary.hpp>
#include <armxfer/rl/ppo.hpp>

#include <filesystem>
#include <string>

namespace armxfer {

/// "arm=N task=NAME state=FIELDS obs=O act=A policy=<params> critic=<params>": what a checkpoint was
/// written for (FIELDS: the task state's `fields`, in file order).
template <class Policy, class Critic, class E>
std::string checkpoint_shape_tag() {
  return concat("arm=", E::dof, " task=", E::task_type::name, " state=", E::State::fields, " obs=", E::obs_dim,
                " act=", E::act_dim, " policy_params=", Policy::net_type::num_params,
                " critic_params=", Critic::num_params);
}

/// The file kind of PPO checkpoints.
inline constexpr std::string_view ppo_checkpoint_kind = "ppo-checkpoint";

/// Saves `ppo` and `env` to `path` atomically.
template <class Policy, class Critic, class E>
void save_checkpoint(const std::filesystem::path& path, const PPO<Policy, Critic>& ppo, const VecEnv<E>& env) {
  ByteWriter w;
  w.write_string(to_text(ppo.config()));
  w.write_string(to_text(env.task().params));
  for (int i = 0; i < E::dof; ++i) w.write(double(env.arm().length(i)));
  ppo.save_state(w);
  env.save_state(w);
  save_container(path, ppo_checkpoint_kind, checkpoint_shape_tag<Policy, Critic, E>(), w.bytes());
}

/// A checkpoint read back: the PPO (config and state) and the environment it was training on.
template <class Policy, class Critic, class E>
struct LoadedCheckpoint {
  PPO<Policy, Critic> ppo;  ///< Trainer with restored state.
  VecEnv<E> env;            ///< Environments with restored state.
};

namespace detail {
template <class T>
T parse_key_values_text(const std::string& text) {
  T obj{};
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string line = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
    if (line.empty()) continue;
    const auto [k, v] = split_override(line);
    set_field(obj, k, v);
  }
  return obj;
}
}  // namespace detail

/// Loads a checkpoint for exactly this policy/critic/environment type; throws `FormatError` on a
/// wrong kind, shape (other arm, task or network), checksum or a truncated file.
template <class Policy, class Critic, class E>
LoadedCheckpoint<Policy, Critic, E> load_checkpoint(const std::filesystem::path& path) {
  const Bytes payload = load_container(path, ppo_checkpoint_kind, checkpoint_shape_tag<Policy, Critic, E>());
  ByteReader r(payload);
  const auto cfg = detail::parse_key_values_text<PPOConfig>(r.read_string("ppo config"));
  const auto params = detail::parse_key_values_text<typename E::task_type::Params>(r.read_string("task params"));
  std::array<typename E::Scalar, E::dof> lengths;
  for (auto& l : lengths) l = static_cast<typename E::Scalar>(r.template read<double>("link length"));
  LoadedCheckpoint<Policy, Critic, E> out{PPO<Policy, Critic>(cfg),
                                          VecEnv<E>(cfg.num_envs, typename E::arm_type(lengths),
                                                    typename E::task_type(params))};
  out.ppo.load_state(r);
  out.env.load_state(r);
  r.expect_end("checkpoint");
  return out;
}

}  // namespace armxfer
