#pragma once
/// @file
/// @brief Aligned trajectory recording (report IV.4): a source and a target arm run their policies
/// on the same episode seeds, step by step, and every step of both is stored side by side.
///
/// ## The recording rule
/// Episode k uses seed `VecEnv<E>::episode_seed(base_seed, k, 0)` for **both** arms (the seed
/// `evaluate` gives its episode k), so both see the same target and start with the end effector at
/// the same task-space point (for arms of the same reach; in units of the reach otherwise). Both
/// environments are stepped in lockstep. Sample t of an episode holds, for each arm, the
/// observation *before* step t, the action taken on it (clipped to [-1, 1], as the environment
/// applies it), and the end-effector position.
///
/// **When one arm finishes first, it is kept frozen at its final state**: its later samples repeat
/// its final observation and end effector with a zero action and its `*_done` flag set, while the
/// other arm keeps going. The episode ends when both have finished (success or step limit), with
/// one last sample holding both final observations (both flags set, zero actions). So every
/// episode has `max(src steps, dst steps) + 1` samples, and the samples where *both* arms were
/// still running are exactly those with `src_done == dst_done == 0` (a prefix of the episode).
///
/// ## File format
/// `save_dataset` writes an armxfer container (see io/binary.hpp) of kind `aligned-dataset` whose
/// shape tag names both arms' sizes and the scalar type, e.g.
/// `src_dof=2 dst_dof=3 src_obs=4 dst_obs=5 scalar=float32`; `load_dataset<N, M>` refuses a file
/// recorded for other arms (naming each size that differs), of another kind, truncated, with a
/// bad checksum, or whose payload is inconsistent, with a `FormatError`.
#include <armxfer/core/concepts.hpp>
#include <armxfer/core/error.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/env/env.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/io/binary.hpp>
#include <armxfer/io/csv.hpp>
#include <armxfer/kinematics/planar_arm.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace armxfer {

/// Aligned recordings of a source arm with `N` joints and a target arm with `M` joints on
/// `Task<Reach>`: one column per sample, episodes stored one after the other.
///
/// Units: observations as the environment gives them (`q / pi`, then `(target - ee) / R`);
/// actions normalised in [-1, 1]; end effectors and targets in units of each arm's reach R.
/// Episode `e` occupies the columns `[offsets[e], offsets[e + 1])`.
template <int N, int M, class Scalar = float>
struct AlignedDataset {
  static_assert(N >= 1 && M >= 1, "AlignedDataset<N, M>: both arms need at least one joint");
  static_assert(std::is_floating_point_v<Scalar>, "AlignedDataset: Scalar must be float or double");

  static constexpr int src_dof = N;  ///< Joints of the source arm.
  static constexpr int dst_dof = M;  ///< Joints of the target arm.
  static constexpr int src_obs_dim = N + Task<Reach>::task_dim;  ///< Source observation size.
  static constexpr int dst_obs_dim = M + Task<Reach>::task_dim;  ///< Target observation size.
  using scalar_type = Scalar;  ///< Scalar type of the samples.

  Eigen::Matrix<Scalar, src_obs_dim, Eigen::Dynamic> src_obs;  ///< Source observations.
  Eigen::Matrix<Scalar, N, Eigen::Dynamic> src_act;            ///< Source actions (clipped).
  Eigen::Matrix<Scalar, dst_obs_dim, Eigen::Dynamic> dst_obs;  ///< Target observations.
  Eigen::Matrix<Scalar, M, Eigen::Dynamic> dst_act;            ///< Target actions (clipped).
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> src_ee;  ///< Source end effector / R (task-space features).
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> dst_ee;  ///< Target end effector / R (task-space features).
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> step;       ///< Step index t within the episode.
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> episode;    ///< Episode index of the sample.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> src_done;   ///< 1 when the source arm had already finished (frozen).
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> dst_done;   ///< 1 when the target arm had already finished (frozen).

  std::vector<std::int64_t> offsets{0};  ///< Episode starts, `episodes() + 1` entries, last = `size()`.
  std::vector<std::uint64_t> seeds;      ///< Episode seeds.
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> targets;         ///< Target of each episode / R.
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> src_steps;  ///< Steps the source arm took per episode.
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> dst_steps;  ///< Steps the target arm took per episode.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> src_success;  ///< 1 when the source arm succeeded.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> dst_success;  ///< 1 when the target arm succeeded.
  Vector<Scalar, N> src_links = Vector<Scalar, N>::Constant(Scalar(1) / Scalar(N));  ///< Source link lengths.
  Vector<Scalar, M> dst_links = Vector<Scalar, M>::Constant(Scalar(1) / Scalar(M));  ///< Target link lengths.

  /// Number of samples (columns).
  [[nodiscard]] Index size() const noexcept { return src_obs.cols(); }
  /// Number of episodes.
  [[nodiscard]] Index episodes() const noexcept { return static_cast<Index>(offsets.size()) - 1; }
  /// Columns `[begin, end)` of episode `e`.
  [[nodiscard]] std::pair<Index, Index> episode_range(Index e) const {
    require(e >= 0 && e < episodes(), "AlignedDataset::episode_range: e", e,
            concat("must be in [0, ", episodes(), ")"));
    return {static_cast<Index>(offsets[std::size_t(e)]), static_cast<Index>(offsets[std::size_t(e) + 1])};
  }
  /// Samples of episode `e`.
  [[nodiscard]] Index episode_length(Index e) const {
    const auto [b, en] = episode_range(e);
    return en - b;
  }
  /// Source joints of sample `i`, normalised (`q / pi`, the observation's joint block).
  [[nodiscard]] Vector<Scalar, N> src_joints(Index i) const { return src_obs.col(i).template head<N>(); }
  /// Target joints of sample `i`, normalised (`q / pi`).
  [[nodiscard]] Vector<Scalar, M> dst_joints(Index i) const { return dst_obs.col(i).template head<M>(); }

  /// Empty string when the dataset is consistent (all per-sample fields have `size()` columns,
  /// offsets start at 0, increase and end at `size()`, episode and step indices agree with the
  /// offsets, flags are 0 or 1, per-episode fields have `episodes()` entries, links positive);
  /// otherwise what is wrong.
  [[nodiscard]] std::string inconsistency() const {
    const Index n = size();
    if (src_act.cols() != n || dst_obs.cols() != n || dst_act.cols() != n || src_ee.cols() != n ||
        dst_ee.cols() != n || step.size() != n || episode.size() != n || src_done.size() != n ||
        dst_done.size() != n)
      return concat("per-sample fields disagree on the number of samples (src_obs has ", n, ")");
    if (offsets.empty() || offsets.front() != 0 || offsets.back() != n)
      return concat("offsets must start at 0 and end at the sample count ", n);
    const Index e = episodes();
    for (Index k = 0; k < e; ++k) {
      const auto b = offsets[std::size_t(k)], en = offsets[std::size_t(k) + 1];
      if (en <= b) return concat("episode ", k, " is empty or its offsets decrease");
      for (auto i = b; i < en; ++i) {
        if (episode[i] != k || step[i] != i - b)
          return concat("sample ", i, " has episode ", episode[i], " step ", step[i], ", expected episode ", k,
                        " step ", i - b);
      }
    }
    if (static_cast<Index>(seeds.size()) != e || targets.cols() != e || src_steps.size() != e ||
        dst_steps.size() != e || src_success.size() != e || dst_success.size() != e)
      return concat("per-episode fields disagree with the ", e, " episodes");
    constexpr std::uint8_t one = 1;
    if ((src_done > one).any() || (dst_done > one).any() || (src_success > one).any() || (dst_success > one).any())
      return "a flag is neither 0 nor 1";
    if (!(src_links.array() > Scalar(0)).all() || !(dst_links.array() > Scalar(0)).all() || !src_links.allFinite() ||
        !dst_links.allFinite())
      return "link lengths must be finite and > 0";
    return {};
  }

  /// Throws `std::invalid_argument` naming the problem unless `inconsistency()` is empty.
  void validate() const {
    const std::string why = inconsistency();
    if (!why.empty()) throw std::invalid_argument(concat("AlignedDataset: ", why));
  }

  /// Resizes every per-sample field to `samples` columns and every per-episode field to
  /// `episode_count` entries (contents unspecified; `offsets` is set to `episode_count + 1` zeros).
  void resize(Index samples, Index episode_count) {
    src_obs.resize(src_obs_dim, samples);
    src_act.resize(N, samples);
    dst_obs.resize(dst_obs_dim, samples);
    dst_act.resize(M, samples);
    src_ee.resize(2, samples);
    dst_ee.resize(2, samples);
    step.resize(samples);
    episode.resize(samples);
    src_done.resize(samples);
    dst_done.resize(samples);
    offsets.assign(std::size_t(episode_count) + 1, 0);
    seeds.assign(std::size_t(episode_count), 0);
    targets.resize(2, episode_count);
    src_steps.resize(episode_count);
    dst_steps.resize(episode_count);
    src_success.resize(episode_count);
    dst_success.resize(episode_count);
  }

  /// The datasets one after the other (episode indices renumbered); all must have the same links.
  [[nodiscard]] static AlignedDataset concatenate(std::span<const AlignedDataset> parts) {
    AlignedDataset out;
    Index samples = 0, eps = 0;
    for (const auto& p : parts) {
      samples += p.size();
      eps += p.episodes();
    }
    out.resize(samples, eps);
    if (!parts.empty()) {
      out.src_links = parts.front().src_links;
      out.dst_links = parts.front().dst_links;
    }
    Index s0 = 0, e0 = 0;
    for (const auto& p : parts) {
      require(p.src_links == out.src_links && p.dst_links == out.dst_links, "AlignedDataset::concatenate: links",
              "(differ)", "every part must be recorded with the same arms");
      const Index n = p.size(), e = p.episodes();
      out.src_obs.middleCols(s0, n) = p.src_obs;
      out.src_act.middleCols(s0, n) = p.src_act;
      out.dst_obs.middleCols(s0, n) = p.dst_obs;
      out.dst_act.middleCols(s0, n) = p.dst_act;
      out.src_ee.middleCols(s0, n) = p.src_ee;
      out.dst_ee.middleCols(s0, n) = p.dst_ee;
      out.step.segment(s0, n) = p.step;
      out.episode.segment(s0, n) = p.episode + static_cast<std::int32_t>(e0);
      out.src_done.segment(s0, n) = p.src_done;
      out.dst_done.segment(s0, n) = p.dst_done;
      for (Index k = 0; k < e; ++k) {
        out.offsets[std::size_t(e0 + k) + 1] = s0 + p.offsets[std::size_t(k) + 1];
        out.seeds[std::size_t(e0 + k)] = p.seeds[std::size_t(k)];
      }
      out.targets.middleCols(e0, e) = p.targets;
      out.src_steps.segment(e0, e) = p.src_steps;
      out.dst_steps.segment(e0, e) = p.dst_steps;
      out.src_success.segment(e0, e) = p.src_success;
      out.dst_success.segment(e0, e) = p.dst_success;
      s0 += n;
      e0 += e;
    }
    return out;
  }
};

/// Records aligned episodes of a source arm and a target arm on `Task<Reach>` (see this file's
/// description for the rule). Holds copies of both environments; the policies are passed to
/// each call (any `PolicyFor` the environment: a PPO `GaussianPolicy`, `ScriptedReach`, a
/// `Transferred` policy). A policy with a `reset()` member is reset at every episode start.
template <class SrcArm, class DstArm>
class AlignedRecorder {
  static_assert(std::is_same_v<typename SrcArm::scalar_type, typename DstArm::scalar_type>,
                "AlignedRecorder<SrcArm, DstArm>: both arms must use the same scalar type");

 public:
  using Scalar = typename SrcArm::scalar_type;        ///< Scalar type.
  using SrcEnv = Env<SrcArm, Task<Reach>>;            ///< Source environment.
  using DstEnv = Env<DstArm, Task<Reach>>;            ///< Target environment.
  using Dataset = AlignedDataset<SrcArm::dof, DstArm::dof, Scalar>;  ///< What is recorded.

  /// A recorder running copies of `src_env` and `dst_env` (arms and task parameters).
  AlignedRecorder(const SrcEnv& src_env, const DstEnv& dst_env) : src_(src_env), dst_(dst_env) {}

  /// The seed both arms get in episode `k` of a recording with `base_seed` (the one `evaluate`
  /// uses for its episode k).
  [[nodiscard]] static constexpr std::uint64_t episode_seed(std::uint64_t base_seed, Index k) noexcept {
    return VecEnv<SrcEnv>::episode_seed(base_seed, k, 0);
  }

  /// Records one episode with `seed` for both arms and returns it as a one-episode dataset.
  template <class SrcPolicy, class DstPolicy>
    requires PolicyFor<SrcPolicy, SrcEnv> && PolicyFor<DstPolicy, DstEnv>
  Dataset record_episode(SrcPolicy& src_policy, DstPolicy& dst_policy, std::uint64_t seed) {
    constexpr int N = SrcArm::dof, K = DstArm::dof;
    const Index cap = Index(std::max(src_.task().params.max_steps, dst_.task().params.max_steps)) + 1;
    Dataset d;
    d.resize(cap, 1);
    d.seeds[0] = seed;
    for (int j = 0; j < N; ++j) d.src_links[j] = src_.arm().length(j);
    for (int j = 0; j < K; ++j) d.dst_links[j] = dst_.arm().length(j);
    typename SrcEnv::Observation os = src_.reset(seed);
    typename DstEnv::Observation od = dst_.reset(seed);
    if constexpr (requires { src_policy.reset(); }) src_policy.reset();
    if constexpr (requires { dst_policy.reset(); }) dst_policy.reset();
    d.targets.col(0) = src_.target() / src_.arm().reach();
    const Scalar inv_rs = Scalar(1) / src_.arm().reach(), inv_rd = Scalar(1) / dst_.arm().reach();
    bool sdone = false, ddone = false, ssucc = false, dsucc = false;
    Index t = 0;
    for (;; ++t) {
      typename SrcEnv::Action as = SrcEnv::Action::Zero();
      typename DstEnv::Action ad = DstEnv::Action::Zero();
      if (!sdone) as = typename SrcEnv::Action(src_policy.act(os)).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
      if (!ddone) ad = typename DstEnv::Action(dst_policy.act(od)).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
      require(t < cap, "AlignedRecorder: steps", t, "exceed the step limits of both environments");
      d.src_obs.col(t) = os;
      d.src_act.col(t) = as;
      d.dst_obs.col(t) = od;
      d.dst_act.col(t) = ad;
      d.src_ee.col(t) = src_.end_effector() * inv_rs;
      d.dst_ee.col(t) = dst_.end_effector() * inv_rd;
      d.step[t] = static_cast<std::int32_t>(t);
      d.episode[t] = 0;
      d.src_done[t] = sdone;
      d.dst_done[t] = ddone;
      if (sdone && ddone) break;
      if (!sdone) {
        const auto r = src_.step(as);
        os = r.observation;
        sdone = r.terminated || r.truncated;
        ssucc = r.terminated;
      }
      if (!ddone) {
        const auto r = dst_.step(ad);
        od = r.observation;
        ddone = r.terminated || r.truncated;
        dsucc = r.terminated;
      }
    }
    const Index n = t + 1;
    d.src_obs.conservativeResize(Eigen::NoChange, n);
    d.src_act.conservativeResize(Eigen::NoChange, n);
    d.dst_obs.conservativeResize(Eigen::NoChange, n);
    d.dst_act.conservativeResize(Eigen::NoChange, n);
    d.src_ee.conservativeResize(Eigen::NoChange, n);
    d.dst_ee.conservativeResize(Eigen::NoChange, n);
    d.step.conservativeResize(n);
    d.episode.conservativeResize(n);
    d.src_done.conservativeResize(n);
    d.dst_done.conservativeResize(n);
    d.offsets = {0, static_cast<std::int64_t>(n)};
    d.src_steps[0] = src_.steps();
    d.dst_steps[0] = dst_.steps();
    d.src_success[0] = ssucc;
    d.dst_success[0] = dsucc;
    return d;
  }

  /// Records `episodes` episodes, episode k with seed `episode_seed(base_seed, k)`.
  template <class SrcPolicy, class DstPolicy>
    requires PolicyFor<SrcPolicy, SrcEnv> && PolicyFor<DstPolicy, DstEnv>
  Dataset record(SrcPolicy& src_policy, DstPolicy& dst_policy, int episodes, std::uint64_t base_seed) {
    require(episodes > 0, "record_aligned: episodes", episodes, "must be > 0");
    std::vector<Dataset> parts;
    parts.reserve(std::size_t(episodes));
    for (int k = 0; k < episodes; ++k) parts.push_back(record_episode(src_policy, dst_policy, episode_seed(base_seed, k)));
    return Dataset::concatenate(parts);
  }

  /// The source environment (its state is that of the last recorded step).
  [[nodiscard]] const SrcEnv& source_env() const noexcept { return src_; }
  /// The target environment (its state is that of the last recorded step).
  [[nodiscard]] const DstEnv& target_env() const noexcept { return dst_; }

 private:
  SrcEnv src_;
  DstEnv dst_;
};

/// Records `episodes` aligned episodes of `src_policy` on copies of `src_env` and `dst_policy` on
/// copies of `dst_env`, both with seed `AlignedRecorder::episode_seed(base_seed, k)` in episode k
/// (see this file's description for what is stored and the rule when one arm finishes first).
template <class SrcArm, class DstArm, class SrcPolicy, class DstPolicy>
  requires PolicyFor<SrcPolicy, Env<SrcArm, Task<Reach>>> && PolicyFor<DstPolicy, Env<DstArm, Task<Reach>>>
AlignedDataset<SrcArm::dof, DstArm::dof, typename SrcArm::scalar_type> record_aligned(
    SrcPolicy& src_policy, DstPolicy& dst_policy, const Env<SrcArm, Task<Reach>>& src_env,
    const Env<DstArm, Task<Reach>>& dst_env, int episodes, std::uint64_t base_seed) {
  AlignedRecorder<SrcArm, DstArm> rec(src_env, dst_env);
  return rec.record(src_policy, dst_policy, episodes, base_seed);
}

namespace detail {

/// `key=value` tokens of a shape tag, in order.
inline std::vector<std::pair<std::string, std::string>> split_shape_tag(std::string_view tag) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t i = 0;
  while (i < tag.size()) {
    while (i < tag.size() && tag[i] == ' ') ++i;
    std::size_t j = i;
    while (j < tag.size() && tag[j] != ' ') ++j;
    if (j > i) {
      const std::string_view tok = tag.substr(i, j - i);
      const std::size_t eq = tok.find('=');
      out.emplace_back(std::string(tok.substr(0, eq)),
                       eq == std::string_view::npos ? std::string() : std::string(tok.substr(eq + 1)));
    }
    i = j;
  }
  return out;
}

/// "dst_dof=4 in the file, expected dst_dof=3; ..." for every key whose value differs.
inline std::string shape_tag_differences(std::string_view in_file, std::string_view expected) {
  const auto a = split_shape_tag(in_file), b = split_shape_tag(expected);
  std::string out;
  auto add = [&](const std::string& s) {
    if (!out.empty()) out += "; ";
    out += s;
  };
  // Plain references, not structured bindings: clang before 16 cannot capture those in a lambda.
  for (const auto& entry : b) {
    const std::string &k = entry.first, &v = entry.second;
    const auto it = std::find_if(a.begin(), a.end(), [&](const auto& p) { return p.first == k; });
    if (it == a.end()) add(concat(k, " missing in the file, expected ", k, "=", v));
    else if (it->second != v) add(concat(k, "=", it->second, " in the file, expected ", k, "=", v));
  }
  for (const auto& entry : a) {
    const std::string &k = entry.first, &v = entry.second;
    if (std::none_of(b.begin(), b.end(), [&](const auto& p) { return p.first == k; }))
      add(concat(k, "=", v, " in the file is not expected"));
  }
  return out;
}

/// Reads and fully checks the container at `path` (kind, then shape tag, naming each size that
/// differs) and returns its payload. `what` names the content in the mismatch message.
inline Bytes load_checked_container(const std::filesystem::path& path, std::string_view kind,
                                    std::string_view shape_tag, std::string_view what) {
  const Bytes file = read_file_bytes(path);
  const ContainerView view = decode_container_any(file, path.string());
  if (view.header.kind != kind)
    throw FormatError(concat(path.string(), ": kind is ", view.header.kind, ", expected ", kind));
  if (view.header.shape_tag != shape_tag)
    throw FormatError(concat(path.string(), ": shape mismatch: ", what, " for other arms: ",
                             shape_tag_differences(view.header.shape_tag, shape_tag), " (file written for \"",
                             view.header.shape_tag, "\", expected \"", shape_tag, "\")"));
  return Bytes(view.payload.begin(), view.payload.end());
}

/// Name of a scalar type in shape tags (`float32`, `float64`).
template <class Scalar>
std::string scalar_tag() {
  return scalar_code_name(scalar_code<Scalar>());
}

}  // namespace detail

/// The container kind of an aligned dataset file.
inline constexpr std::string_view aligned_dataset_kind = "aligned-dataset";

/// The shape tag of an `AlignedDataset<N, M, Scalar>` file, e.g.
/// `src_dof=2 dst_dof=3 src_obs=4 dst_obs=5 scalar=float32`.
template <int N, int M, class Scalar = float>
std::string dataset_shape_tag() {
  using D = AlignedDataset<N, M, Scalar>;
  return concat("src_dof=", N, " dst_dof=", M, " src_obs=", D::src_obs_dim, " dst_obs=", D::dst_obs_dim,
                " scalar=", detail::scalar_tag<Scalar>());
}

/// Writes `d` to `path` atomically as a container of kind `aligned-dataset` (shape tag
/// `dataset_shape_tag<N, M, Scalar>()`); throws `std::invalid_argument` when `d` is inconsistent
/// and `IoError` when the file cannot be written.
template <int N, int M, class Scalar>
void save_dataset(const AlignedDataset<N, M, Scalar>& d, const std::filesystem::path& path) {
  d.validate();
  ByteWriter w;
  w.write_matrix(d.src_obs).write_matrix(d.src_act).write_matrix(d.dst_obs).write_matrix(d.dst_act);
  w.write_matrix(d.src_ee).write_matrix(d.dst_ee).write_matrix(d.step).write_matrix(d.episode);
  w.write_matrix(d.src_done).write_matrix(d.dst_done);
  w.write_vector(d.offsets).write_vector(d.seeds);
  w.write_matrix(d.targets).write_matrix(d.src_steps).write_matrix(d.dst_steps);
  w.write_matrix(d.src_success).write_matrix(d.dst_success);
  w.write_matrix(d.src_links).write_matrix(d.dst_links);
  save_container(path, aligned_dataset_kind, dataset_shape_tag<N, M, Scalar>(), w.bytes());
}

/// Reads an `AlignedDataset<N, M, Scalar>` written by `save_dataset`. Throws `IoError` when the
/// file cannot be read, and `FormatError` when it is refused: not an armxfer file, another format
/// version, truncated, corrupt (checksum, or an inconsistent payload), another kind, or recorded
/// for other arms (the message names each size that differs, e.g. `dst_dof=4 in the file,
/// expected dst_dof=3`).
template <int N, int M, class Scalar = float>
AlignedDataset<N, M, Scalar> load_dataset(const std::filesystem::path& path) {
  const Bytes payload =
      detail::load_checked_container(path, aligned_dataset_kind, dataset_shape_tag<N, M, Scalar>(), "aligned dataset recorded");
  AlignedDataset<N, M, Scalar> d;
  try {
    ByteReader r(payload);
    r.read_matrix(d.src_obs, "src_obs");
    r.read_matrix(d.src_act, "src_act");
    r.read_matrix(d.dst_obs, "dst_obs");
    r.read_matrix(d.dst_act, "dst_act");
    r.read_matrix(d.src_ee, "src_ee");
    r.read_matrix(d.dst_ee, "dst_ee");
    r.read_matrix(d.step, "step");
    r.read_matrix(d.episode, "episode");
    r.read_matrix(d.src_done, "src_done");
    r.read_matrix(d.dst_done, "dst_done");
    d.offsets = r.read_vector<std::int64_t>("offsets");
    d.seeds = r.read_vector<std::uint64_t>("seeds");
    r.read_matrix(d.targets, "targets");
    r.read_matrix(d.src_steps, "src_steps");
    r.read_matrix(d.dst_steps, "dst_steps");
    r.read_matrix(d.src_success, "src_success");
    r.read_matrix(d.dst_success, "dst_success");
    r.read_matrix(d.src_links, "src_links");
    r.read_matrix(d.dst_links, "dst_links");
    r.expect_end("the aligned dataset");
  } catch (const FormatError& e) {
    throw FormatError(concat(path.string(), ": ", e.what()));
  }
  const std::string why = d.inconsistency();
  if (!why.empty()) throw FormatError(concat(path.string(), ": corrupt data: ", why));
  return d;
}

/// Writes `d` as CSV for Python users, one row per sample, columns:
/// `episode, step, src_done, dst_done, src_obs0..src_obs{N+1}, src_act0..src_act{N-1},
/// dst_obs0..dst_obs{M+1}, dst_act0..dst_act{M-1}, src_ee_x, src_ee_y, dst_ee_x, dst_ee_y`
/// (units as in `AlignedDataset`). Written atomically; throws `IoError` on failure.
template <int N, int M, class Scalar>
void export_csv(const AlignedDataset<N, M, Scalar>& d, const std::filesystem::path& path) {
  using D = AlignedDataset<N, M, Scalar>;
  std::vector<std::string> cols{"episode", "step", "src_done", "dst_done"};
  for (int j = 0; j < D::src_obs_dim; ++j) cols.push_back(concat("src_obs", j));
  for (int j = 0; j < N; ++j) cols.push_back(concat("src_act", j));
  for (int j = 0; j < D::dst_obs_dim; ++j) cols.push_back(concat("dst_obs", j));
  for (int j = 0; j < M; ++j) cols.push_back(concat("dst_act", j));
  for (const char* c : {"src_ee_x", "src_ee_y", "dst_ee_x", "dst_ee_y"}) cols.emplace_back(c);
  CsvWriter csv(cols);
  std::vector<double> row(cols.size());
  for (Index i = 0; i < d.size(); ++i) {
    std::size_t k = 0;
    row[k++] = d.episode[i];
    row[k++] = d.step[i];
    row[k++] = d.src_done[i];
    row[k++] = d.dst_done[i];
    for (int j = 0; j < D::src_obs_dim; ++j) row[k++] = d.src_obs(j, i);
    for (int j = 0; j < N; ++j) row[k++] = d.src_act(j, i);
    for (int j = 0; j < D::dst_obs_dim; ++j) row[k++] = d.dst_obs(j, i);
    for (int j = 0; j < M; ++j) row[k++] = d.dst_act(j, i);
    row[k++] = d.src_ee(0, i);
    row[k++] = d.src_ee(1, i);
    row[k++] = d.dst_ee(0, i);
    row[k++] = d.dst_ee(1, i);
    csv.row(row);
  }
  csv.save(path);
}

}  // namespace armxfer
