#pragma once
/// @file
/// @brief Branch-free sine/cosine shared by every kinematics code path.
///
/// `sincos` is written as plain arithmetic (Cody-Waite reduction to [-pi/4, pi/4], Cephes
/// minimax polynomials), so a compiler vectorizes it across a batch, and the scalar and SIMD
/// paths give bit-identical results (build with `-ffp-contract=off`, as armxfer's own targets
/// do). Accuracy: within 2 ulp of `std::sin`/`std::cos` for |x| < 1e4.
#include <cmath>
#include <type_traits>

namespace armxfer {

/// Sine and cosine of `x` (radians), written to `s` and `c`.
template <class Scalar>
inline void sincos(Scalar x, Scalar& s, Scalar& c) noexcept {
  static_assert(std::is_floating_point_v<Scalar>, "sincos: Scalar must be float or double");
  Scalar r, z, ps, pc;
  int q;
  if constexpr (sizeof(Scalar) == 4) {
    const float k = (x * 0.636619772367581343f + 0x1.8p23f) - 0x1.8p23f;  // round(x * 2/pi)
    q = static_cast<int>(k);
    r = ((x - k * 1.5703125f) - k * 4.837512969970703125e-4f) - k * 7.54978995489188216e-8f;
    z = r * r;
    ps = r + r * z * (-1.6666654611e-1f + z * (8.3321608736e-3f + z * -1.9515295891e-4f));
    pc = 1.0f - 0.5f * z +
         z * z * (4.166664568298827e-2f + z * (-1.388731625493765e-3f + z * 2.443315711809948e-5f));
  } else {
    const double k = (x * 0.636619772367581343076 + 0x1.8p52) - 0x1.8p52;
    q = static_cast<int>(k);
    r = ((x - k * 1.57079632673412561417e+00) - k * 6.07710050630396597660e-11) -
        k * 2.02226624871116645580e-21;
    z = r * r;
    ps = r + r * z *
                 (-1.66666666666666307295e-1 +
                  z * (8.33333333332211858878e-3 +
                       z * (-1.98412698295895385996e-4 +
                            z * (2.75573136213857245213e-6 +
                                 z * (-2.50507477628578072866e-8 + z * 1.58962301576546568060e-10)))));
    pc = 1.0 - 0.5 * z +
         z * z *
             (4.16666666666665929218e-2 +
              z * (-1.38888888888730564116e-3 +
                   z * (2.48015872888517045348e-5 +
                        z * (-2.75573141792967388112e-7 +
                             z * (2.08757008419747316778e-9 + z * -1.13585365213876817300e-11)))));
  }
  const bool swap = (q & 1) != 0;
  const Scalar s0 = swap ? pc : ps;
  const Scalar c0 = swap ? ps : pc;
  s = (q & 2) ? -s0 : s0;
  c = ((q + 1) & 2) ? -c0 : c0;
}

/// Clamps `x` to [lo, hi] (branch-free form that vectorizes).
template <class Scalar>
constexpr Scalar clamp(Scalar x, Scalar lo, Scalar hi) noexcept {
  const Scalar y = x < lo ? lo : x;
  return y > hi ? hi : y;
}

}  // namespace armxfer
