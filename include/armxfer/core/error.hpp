#pragma once
/// @file
/// @brief Error helpers: every bad input names the offending field and value.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace armxfer {

/// Formats any streamable values into one string.
template <class... Ts>
std::string concat(const Ts&... parts) {
  std::ostringstream os;
  os.precision(9);
  (os << ... << parts);
  return os.str();
}

/// Throws `std::invalid_argument("<field> = <value>: <why>")` unless `ok`.
template <class T>
void require(bool ok, std::string_view field, const T& value, std::string_view why) {
  if (!ok) throw std::invalid_argument(concat(field, " = ", value, ": ", why));
}

/// Throws unless `value` is finite and strictly positive.
template <class T>
void require_positive(std::string_view field, T value) {
  require(std::isfinite(static_cast<double>(value)) && value > T(0), field, value,
          "must be finite and > 0");
}

/// Throws unless `value` is finite and >= 0.
template <class T>
void require_non_negative(std::string_view field, T value) {
  require(std::isfinite(static_cast<double>(value)) && value >= T(0), field, value,
          "must be finite and >= 0");
}

/// Thrown when training meets a NaN or infinity; the message names the iteration and quantity.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown when a file on disk is refused: wrong magic, version, shapes, checksum or length.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace armxfer
