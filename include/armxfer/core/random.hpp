#pragma once
/// @file
/// @brief Seeded, platform-independent random streams.
///
/// Every random number in armxfer comes from an `Rng` whose seed is derived from a user seed by
/// `derive_seed`, so results depend on seeds only (never on thread count or scheduling). The
/// generator is xoshiro256** seeded through SplitMix64; the distributions are implemented here
/// (not `<random>`'s, whose output differs between standard libraries).
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace armxfer {

/// SplitMix64 finalizer: a bijective 64-bit mix, used to derive independent seeds.
constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Seed of sub-stream `stream` of `seed`: distinct streams give statistically independent seeds.
constexpr std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  return splitmix64(splitmix64(seed) ^ splitmix64(stream + 0x632BE59BD9B4E019ull));
}

/// xoshiro256** pseudo-random generator with uniform and normal draws.
///
/// Satisfies `std::uniform_random_bit_generator`. Copying an `Rng` copies its state, so a copy
/// replays the same stream (used by checkpoints to resume bit-identically).
class Rng {
 public:
  using result_type = std::uint64_t;  ///< Output type: 64 random bits.

  /// A generator whose whole state is derived from `seed`.
  explicit constexpr Rng(std::uint64_t seed = 0) noexcept { reseed(seed); }

  /// Restarts the stream from `seed`.
  constexpr void reseed(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (auto& w : s_) {
      x += 0x9E3779B97F4A7C15ull;
      w = splitmix64(x);
    }
  }

  /// Smallest output.
  static constexpr result_type min() noexcept { return 0; }
  /// Largest output.
  static constexpr result_type max() noexcept { return ~result_type{0}; }

  /// Next 64 random bits.
  constexpr result_type operator()() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), with 53 (double) or 24 (float) random bits.
  template <class Scalar = double>
  constexpr Scalar uniform() noexcept {
    if constexpr (sizeof(Scalar) <= 4) {
      return static_cast<Scalar>((*this)() >> 40) * Scalar(0x1.0p-24);
    } else {
      return static_cast<Scalar>((*this)() >> 11) * Scalar(0x1.0p-53);
    }
  }

  /// Uniform in [lo, hi).
  template <class Scalar = double>
  constexpr Scalar uniform(Scalar lo, Scalar hi) noexcept {
    return lo + (hi - lo) * uniform<Scalar>();
  }

  /// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-64 * n).
  constexpr std::uint64_t below(std::uint64_t n) noexcept {
    __extension__ using u128 = unsigned __int128;
    return static_cast<std::uint64_t>((static_cast<u128>((*this)()) * n) >> 64);
  }

  /// Standard normal draw (Box-Muller in double; no cached second draw, so `state()` is the whole
  /// state and a restored generator continues exactly).
  template <class Scalar = double>
  Scalar normal() noexcept {
    double u1 = uniform<double>();
    const double u2 = uniform<double>();
    if (u1 < 1e-300) u1 = 1e-300;
    return static_cast<Scalar>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2));
  }

  /// The raw state, for checkpoints.
  [[nodiscard]] constexpr const std::array<std::uint64_t, 4>& state() const noexcept { return s_; }
  /// Restores a state from `state()`.
  constexpr void set_state(const std::array<std::uint64_t, 4>& s) noexcept {
    s_ = s;
  }

  /// Same state, same future stream.
  friend constexpr bool operator==(const Rng&, const Rng&) = default;

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  std::array<std::uint64_t, 4> s_{};
};

}  // namespace armxfer
