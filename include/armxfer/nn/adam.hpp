#pragma once
/// @file
/// @brief The Adam optimizer over a flat parameter buffer, global gradient-norm clipping and a
/// finiteness check.
#include <armxfer/core/error.hpp>
#include <armxfer/core/types.hpp>
#include <cmath>
#include <cstdint>
#include <Eigen/Core>
#include <stdexcept>

namespace armxfer {

/// @brief Whether every entry of `x` is finite (no NaN, no infinity).
/// @param x any Eigen matrix, array or expression.
template <class Derived>
[[nodiscard]] bool all_finite(const Eigen::DenseBase<Derived>& x) {
  return x.derived().allFinite();
}

/// @brief Scales `grads` in place so that its global L2 norm is at most `max_norm`
/// (`grads *= max_norm / (norm + 1e-6)` when `norm > max_norm`, as PyTorch's `clip_grad_norm_`).
///
/// A non-finite norm leaves `grads` unchanged; check the returned value with `std::isfinite`.
/// @param grads the gradient buffer (a writable vector, map or block).
/// @param max_norm the largest norm allowed; must be finite and > 0.
/// @return the global L2 norm before clipping (accumulated in double precision).
template <class Derived>
double clip_grad_norm(const Eigen::MatrixBase<Derived>& grads, double max_norm) {
  require_positive("max_norm", max_norm);
  auto& g = const_cast<Derived&>(grads.derived());
  const double norm = std::sqrt(g.template cast<double>().squaredNorm());
  if (norm > max_norm) {
    g *= static_cast<typename Derived::Scalar>(max_norm / (norm + 1e-6));
  }
  return norm;
}

/// @brief The hyper-parameters of `Adam` (defaults: PPO's, Huang et al. 2022).
/// @tparam Scalar the floating-point type.
template <class Scalar>
struct AdamConfig {
  /// @brief The learning rate (step size), finite and > 0.
  Scalar lr = Scalar(3e-4);
  /// @brief The decay of the first-moment average, in [0, 1).
  Scalar beta1 = Scalar(0.9);
  /// @brief The decay of the second-moment average, in [0, 1).
  Scalar beta2 = Scalar(0.999);
  /// @brief Added to the root of the second moment, finite and > 0.
  Scalar eps = Scalar(1e-5);

  /// @brief Throws `std::invalid_argument` naming the first invalid field and its value.
  void validate() const {
    require_positive("lr", lr);
    require(std::isfinite(static_cast<double>(beta1)) && beta1 >= Scalar(0) && beta1 < Scalar(1),
            "beta1", beta1, "must be in [0, 1)");
    require(std::isfinite(static_cast<double>(beta2)) && beta2 >= Scalar(0) && beta2 < Scalar(1),
            "beta2", beta2, "must be in [0, 1)");
    require_positive("eps", eps);
  }
};

/// @brief Adam (Kingma & Ba 2015) with bias correction, over one flat parameter buffer.
///
/// Per step `t` (from 1): `m = b1 m + (1 - b1) g`, `v = b2 v + (1 - b2) g^2`,
/// `p -= lr / (1 - b1^t) * m / (sqrt(v / (1 - b2^t)) + eps)` (PyTorch's formulation). The state
/// `(m, v, t)` is exposed for checkpoints.
/// @tparam ScalarT the floating-point type.
template <class ScalarT = float>
class Adam {
 public:
  /// @brief The floating-point type.
  using Scalar = ScalarT;
  /// @brief The hyper-parameters.
  using Config = AdamConfig<Scalar>;
  /// @brief The flat buffer type.
  using Buffer = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  /// @brief An optimizer for `size` parameters with the default configuration.
  /// @param size the number of parameters, >= 0.
  explicit Adam(Index size) : Adam(size, Config{}) {}

  /// @brief An optimizer for `size` parameters.
  /// @param size the number of parameters, >= 0.
  /// @param config the hyper-parameters; validated (throws `std::invalid_argument`).
  Adam(Index size, const Config& config) : config_(config) {
    require(size >= 0, "size", size, "must be >= 0");
    config_.validate();
    m_ = Buffer::Zero(size);
    v_ = Buffer::Zero(size);
  }

  /// @brief One update with the configured learning rate.
  /// @param params the parameters, updated in place (length `size()`).
  /// @param grads the gradient (length `size()`); must be finite, or `NumericalError` is thrown
  ///        and neither the parameters nor the state change.
  void step(Eigen::Ref<Buffer> params, const Eigen::Ref<const Buffer>& grads) {
    step(params, grads, config_.lr);
  }

  /// @brief One update with learning rate `lr` (for annealing schedules).
  /// @param params the parameters, updated in place (length `size()`).
  /// @param grads the gradient (length `size()`); must be finite, or `NumericalError` is thrown
  ///        and neither the parameters nor the state change.
  /// @param lr the learning rate of this step, finite and >= 0.
  void step(Eigen::Ref<Buffer> params, const Eigen::Ref<const Buffer>& grads, Scalar lr) {
    if (params.size() != size() || grads.size() != size()) {
      throw std::invalid_argument(concat("Adam::step: params (", params.size(), ") and grads (",
                                         grads.size(), ") must both have size() = ", size(),
                                         " entries"));
    }
    require_non_negative("lr", lr);
    if (!all_finite(grads)) {
      throw NumericalError(concat("Adam::step: non-finite gradient at step ", t_ + 1));
    }
    ++t_;
    const Scalar b1 = config_.beta1;
    const Scalar b2 = config_.beta2;
    const double td = static_cast<double>(t_);
    const Scalar bias1 = Scalar(1.0 - std::pow(static_cast<double>(b1), td));
    const Scalar bias2 = Scalar(1.0 - std::pow(static_cast<double>(b2), td));
    const Scalar step_size = lr / bias1;
    const Scalar inv_sqrt_bias2 = Scalar(1.0 / std::sqrt(static_cast<double>(bias2)));
    m_.array() = b1 * m_.array() + (Scalar(1) - b1) * grads.array();
    v_.array() = b2 * v_.array() + (Scalar(1) - b2) * grads.array().square();
    params.array() -= step_size * m_.array() / (v_.array().sqrt() * inv_sqrt_bias2 + config_.eps);
  }

  /// @brief Forgets the moments and the step count.
  void reset() {
    m_.setZero();
    v_.setZero();
    t_ = 0;
  }

  /// @brief The number of parameters.
  [[nodiscard]] Index size() const noexcept { return m_.size(); }
  /// @brief The hyper-parameters.
  [[nodiscard]] const Config& config() const noexcept { return config_; }
  /// @brief Replaces the learning rate (validated).
  /// @param lr the new learning rate, finite and > 0.
  void set_lr(Scalar lr) {
    require_positive("lr", lr);
    config_.lr = lr;
  }
  /// @brief The first-moment average `m`.
  [[nodiscard]] const Buffer& m() const noexcept { return m_; }
  /// @brief The second-moment average `v`.
  [[nodiscard]] const Buffer& v() const noexcept { return v_; }
  /// @brief The number of steps taken, `t`.
  [[nodiscard]] std::int64_t t() const noexcept { return t_; }
  /// @brief The bias correction of the first moment at the current step, `1 - beta1^t`.
  [[nodiscard]] double bias_correction1() const noexcept {
    return 1.0 - std::pow(static_cast<double>(config_.beta1), static_cast<double>(t_));
  }
  /// @brief The bias correction of the second moment at the current step, `1 - beta2^t`.
  [[nodiscard]] double bias_correction2() const noexcept {
    return 1.0 - std::pow(static_cast<double>(config_.beta2), static_cast<double>(t_));
  }

  /// @brief Restores a checkpointed state.
  /// @param m the first-moment average (length `size()`).
  /// @param v the second-moment average (length `size()`, entries finite and >= 0).
  /// @param t the number of steps taken, >= 0.
  void set_state(const Eigen::Ref<const Buffer>& m, const Eigen::Ref<const Buffer>& v, std::int64_t t) {
    require(m.size() == size(), "m.size()", m.size(), "must equal size()");
    require(v.size() == size(), "v.size()", v.size(), "must equal size()");
    require(t >= 0, "t", t, "must be >= 0");
    require(all_finite(m), "m", "(vector)", "must be finite");
    require(all_finite(v) && (v.array() >= Scalar(0)).all(), "v", "(vector)",
            "must be finite and >= 0");
    m_ = m;
    v_ = v;
    t_ = t;
  }

 private:
  Config config_;
  Buffer m_;
  Buffer v_;
  std::int64_t t_ = 0;
};

}  // namespace armxfer
