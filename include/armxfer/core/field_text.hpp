#pragma once
/// @file
/// @brief The text and JSON forms of one field value of a reflected parameter struct (the table
/// in `reflect.hpp`): formatting, strict parsing with errors that name the key and the value.
#include <array>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <ranges>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/core/reflected.hpp"

namespace armxfer {

namespace detail {

/// True for `std::array<T, N>`.
template <class T>
struct IsStdArray : std::false_type {};
/// True for `std::array<T, N>`.
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

/// An enum that lists its names through an ADL-found `reflect_enum_names(E)`.
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  { reflect_enum_names(e) } -> std::ranges::range;
};

/// A field type that has one text form: arithmetic, enum or `std::string`.
template <class T>
concept ScalarField = std::is_arithmetic_v<T> || std::is_enum_v<T> || std::same_as<T, std::string>;

/// A `std::array` of non-string scalars, written as a comma-separated list.
template <class T>
concept ArrayField = IsStdArray<T>::value && ScalarField<typename T::value_type> &&
                     !std::same_as<typename T::value_type, std::string>;

/// Any field type this header can read and write.
template <class T>
concept SupportedField = ScalarField<T> || ArrayField<T> || Reflected<T>;

/// Formats an arithmetic value with `std::to_chars` (shortest round-trip form for floating point).
template <class T>
  requires std::is_arithmetic_v<T>
std::string format_number(T value) {
  if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else {
    std::array<char, 64> buf{};
    const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), value);
    return std::string(buf.data(), res.ptr);
  }
}

/// Human-readable name of a field type, for error messages.
template <class T>
std::string type_description() {
  if constexpr (std::is_same_v<T, bool>) {
    return "true, false, 1 or 0";
  } else if constexpr (std::is_floating_point_v<T>) {
    return std::string("a number (") + (sizeof(T) == 4 ? "float" : sizeof(T) == 8 ? "double" : "long double") + ")";
  } else if constexpr (std::is_integral_v<T>) {
    return "an integer in [" + format_number(+std::numeric_limits<T>::min()) + ", " +
           format_number(+std::numeric_limits<T>::max()) + "]";
  } else if constexpr (NamedEnum<T>) {
    std::string out = "one of:";
    for (const auto& [value, name] : reflect_enum_names(T{})) {
      (void)value;
      out += ' ';
      out += name;
    }
    return out;
  } else if constexpr (std::is_enum_v<T>) {
    return type_description<std::underlying_type_t<T>>();
  } else {
    return "a string";
  }
}

/// Parses `text` into an arithmetic value with `std::from_chars`; returns an empty string on
/// success, else why it failed.
template <class T>
  requires std::is_arithmetic_v<T>
std::string parse_number(std::string_view text, T& out) {
  if constexpr (std::is_same_v<T, bool>) {
    if (text == "true" || text == "1") {
      out = true;
    } else if (text == "false" || text == "0") {
      out = false;
    } else {
      return "expected " + type_description<T>();
    }
    return {};
  } else {
    T value{};
    const char* first = text.data();
    const char* last = text.data() + text.size();
    const auto res = std::from_chars(first, last, value);
    if (res.ec == std::errc::result_out_of_range) return "out of range for " + type_description<T>();
    if (res.ec != std::errc{} || res.ptr != last || text.empty()) return "expected " + type_description<T>();
    out = value;
    return {};
  }
}

/// Parses `text` into a scalar field; empty string on success, else why it failed.
template <class T>
  requires ScalarField<T>
std::string parse_scalar(std::string_view text, T& out) {
  if constexpr (std::same_as<T, std::string>) {
    out.assign(text);
    return {};
  } else if constexpr (NamedEnum<T>) {
    for (const auto& [value, name] : reflect_enum_names(T{})) {
      if (std::string_view(name) == text) {
        out = value;
        return {};
      }
    }
    return "expected " + type_description<T>();
  } else if constexpr (std::is_enum_v<T>) {
    std::underlying_type_t<T> raw{};
    std::string why = parse_number(text, raw);
    if (why.empty()) out = static_cast<T>(raw);
    return why;
  } else {
    return parse_number(text, out);
  }
}

/// Text form of a scalar field (see the table in this file's description).
template <class T>
  requires ScalarField<T>
std::string format_scalar(const T& value) {
  if constexpr (std::same_as<T, std::string>) {
    return value;
  } else if constexpr (NamedEnum<T>) {
    for (const auto& [v, name] : reflect_enum_names(T{})) {
      if (v == value) return std::string(name);
    }
    return format_number(static_cast<std::underlying_type_t<T>>(value));
  } else if constexpr (std::is_enum_v<T>) {
    return format_number(static_cast<std::underlying_type_t<T>>(value));
  } else {
    return format_number(value);
  }
}


/// Text form of any non-struct field: a scalar, or an array as comma-separated scalars.
template <class T>
  requires(ScalarField<T> || ArrayField<T>)
std::string format_leaf(const T& value) {
  if constexpr (ArrayField<T>) {
    std::string out;
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i) out += ',';
      out += format_scalar(value[i]);
    }
    return out;
  } else {
    return format_scalar(value);
  }
}

/// Throws the standard "key = "text": why" error.
[[noreturn]] inline void throw_bad_value(std::string_view key, std::string_view text, std::string_view why) {
  throw std::invalid_argument(concat(key, " = \"", text, "\": ", why));
}

/// Parses `text` into any non-struct field; throws `std::invalid_argument` naming `key` and `text`.
template <class T>
  requires(ScalarField<T> || ArrayField<T>)
void parse_leaf(std::string_view key, std::string_view text, T& out) {
  if constexpr (ArrayField<T>) {
    std::string_view body = text;
    if (body.size() >= 2 && body.front() == '[' && body.back() == ']') body = body.substr(1, body.size() - 2);
    T parsed = out;
    std::size_t count = 0;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = body.find(',', start);
      const std::string_view part = body.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      if (count < parsed.size()) {
        const std::string why = parse_scalar(part, parsed[count]);
        if (!why.empty()) throw_bad_value(key, text, concat("element ", count, " (\"", part, "\"): ", why));
      }
      ++count;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (count != parsed.size()) {
      throw_bad_value(key, text, concat("expected ", parsed.size(), " comma-separated values, got ", count));
    }
    out = parsed;
  } else {
    const std::string why = parse_scalar(text, out);
    if (!why.empty()) throw_bad_value(key, text, why);
  }
}

/// `prefix.name`, or `name` when `prefix` is empty.
inline std::string join_key(std::string_view prefix, std::string_view name) {
  std::string out;
  out.reserve(prefix.size() + name.size() + 1);
  out.append(prefix);
  if (!prefix.empty()) out += '.';
  out.append(name);
  return out;
}

}  // namespace detail

}  // namespace armxfer
