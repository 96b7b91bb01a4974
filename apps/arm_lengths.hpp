#pragma once
// Link lengths from the command line: `--set arm.lengths=L0,L1,...` for a command of one arm,
// `--set arm.source.lengths=...` and `--set arm.target.lengths=...` for the study and the
// two-arm commands. Lengths are in any length unit (the tasks measure in units of the reach).
#include <armxfer/core/error.hpp>
#include <armxfer/core/reflect.hpp>
#include <armxfer/kinematics/planar_arm.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace armxfer::cli {

/// The arm of `N` joints that `text` ("L0,L1,...", one positive finite length per joint)
/// describes; throws `std::invalid_argument` naming `key`, the text and what is wrong.
template <int N>
PlanarArm<N> parse_arm_lengths(std::string_view key, std::string_view text) {
  std::array<float, N> l{};
  int count = 0;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t comma = text.find(',', pos);
    const std::string item(text.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos));
    double v = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size())
      throw std::invalid_argument(concat(key, " = \"", text, "\": \"", item, "\" is not a number"));
    if (!std::isfinite(v) || v <= 0)
      throw std::invalid_argument(concat(key, " = \"", text, "\": link ", count, " length ", v, " must be finite and > 0"));
    if (count < N) l[std::size_t(count)] = float(v);
    ++count;
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  if (count != N)
    throw std::invalid_argument(concat(key, " = \"", text, "\": ", count, " lengths for an arm of ", N,
                                       " joints (one per joint)"));
  return PlanarArm<N>(l);
}

/// The arm of `N` joints set by the override `key=...` among `overrides` (the last one wins), or
/// `PlanarArm<N>::uniform()` when there is none.
template <int N>
PlanarArm<N> arm_from_overrides(std::string_view key, std::span<const std::string> overrides) {
  PlanarArm<N> arm = PlanarArm<N>::uniform();
  for (const std::string& o : overrides) {
    const auto [k, v] = split_override(o);
    if (k == key) arm = parse_arm_lengths<N>(key, v);
  }
  return arm;
}

/// "L0,L1,..." of `arm`, each the shortest text that reads back as the same float.
template <int N>
std::string arm_lengths_text(const PlanarArm<N>& arm) {
  std::string out;
  for (int i = 0; i < N; ++i) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, float(arm.length(i)));
    out += (i ? "," : "") + std::string(buf, r.ptr);
  }
  return out;
}

}  // namespace armxfer::cli
