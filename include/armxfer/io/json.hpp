#pragma once
/// @file
/// @brief JSON documents read and written with nlohmann-json (`nlohmann::ordered_json`): a
/// builder (`JsonWriter`), a read-only view of a parsed document (`JsonValue`, `parse_json`,
/// `read_json_file`), and reflected parameter structs to and from JSON (`to_json`, `from_json`).
///
/// Parsing is strict RFC 8259 (no comments, no trailing commas), and refuses duplicate keys and
/// nesting deeper than 512 levels; every refusal is a `FormatError` that names the document.
/// Invalid UTF-8 in a string is written as U+FFFD.
/// Numbers: integers are kept exactly (64 bits), others as `double`; a `float` is written in its
/// shortest round-trip form (`0.1f` as `0.1`), and NaN and infinities as `null`.
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "armxfer/core/error.hpp"
#include "armxfer/core/reflect.hpp"
#include "armxfer/io/json_value.hpp"
#include "armxfer/io/json_writer.hpp"

namespace armxfer {

namespace detail {

/// Sets one non-struct field from a JSON value; throws `std::invalid_argument` naming `key`.
template <class F>
void assign_json_leaf(F& field, const JsonValue& v, const std::string& key) {
  auto mismatch = [&](std::string_view want) {
    std::string shown = v.is_string() ? v.as_string() : v.is_number() ? v.number_text() : std::string(JsonValue::type_name(v.type()));
    throw std::invalid_argument(concat(key, " = \"", shown, "\" (JSON ", JsonValue::type_name(v.type()), "): expected ", want));
  };
  if constexpr (ArrayField<F>) {
    if (!v.is_array()) mismatch(concat("an array of ", field.size()));
    if (v.size() != field.size()) mismatch(concat("an array of ", field.size(), ", got ", v.size(), " elements"));
    F parsed = field;
    for (std::size_t i = 0; i < field.size(); ++i) assign_json_leaf(parsed[i], v.at(i), concat(key, "[", i, "]"));
    field = parsed;
  } else if constexpr (std::same_as<F, std::string>) {
    if (!v.is_string()) mismatch("a string");
    field = v.as_string();
  } else if constexpr (std::is_same_v<F, bool>) {
    if (!v.is_bool()) mismatch("true or false");
    field = v.as_bool();
  } else if constexpr (NamedEnum<F>) {
    if (v.is_string()) {
      parse_leaf(key, v.as_string(), field);
    } else {
      mismatch(type_description<F>());
    }
  } else {
    if constexpr (std::is_floating_point_v<F>) {
      if (v.is_null()) {  // to_json writes NaN and infinities as null
        field = std::numeric_limits<F>::quiet_NaN();
        return;
      }
    }
    if (!v.is_number()) mismatch(type_description<F>());
    parse_leaf(key, v.number_text(), field);
  }
}

}  // namespace detail

namespace detail {

/// The worker of `from_json`, applied in place.
template <class T>
  requires Reflected<T>
void from_json_into(const JsonValue& v, T& obj, std::string_view prefix = {}) {
  if (!v.is_object()) {
    throw std::invalid_argument(concat(prefix.empty() ? std::string_view("JSON") : prefix, ": expected an object, got ",
                                       JsonValue::type_name(v.type())));
  }
  for (const auto& entry : v.as_object()) {
    const std::string& k = entry.first;  // (no structured binding: clang 14 cannot capture one)
    const JsonValue& member = entry.second;
    const std::string key = detail::join_key(prefix, k);
    bool found = false;
    for_each_field(obj, [&](std::string_view name, auto& field) {
      if (found || name != k) return;
      found = true;
      using F = std::remove_cvref_t<decltype(field)>;
      if constexpr (Reflected<F>) {
        from_json_into(member, field, key);
      } else {
        detail::assign_json_leaf(field, member, key);
      }
    });
    if (!found) {
      std::string valid;
      for_each_field(obj, [&](std::string_view name, const auto&) {
        if (!valid.empty()) valid += ", ";
        valid += detail::join_key(prefix, name);
      });
      throw std::invalid_argument(concat("unknown key \"", key, "\"; valid keys: ", valid));
    }
  }
}

}  // namespace detail

/// Sets the fields of `obj` named in the JSON object `v` (recursively for nested structs); fields
/// absent from `v` keep their values, and `null` reads as NaN for floating-point fields.
///
/// Throws `std::invalid_argument` naming the key for a value of the wrong type or one that does not
/// fit, and listing the valid keys for an unknown key; `obj` is then unchanged. `prefix` is shown
/// before keys in messages.
template <class T>
  requires Reflected<T>
void from_json(const JsonValue& v, T& obj, std::string_view prefix = {}) {
  T updated = obj;
  detail::from_json_into(v, updated, prefix);
  obj = std::move(updated);
}

/// Parses `text` as JSON and sets the fields of `obj` from it (see the other `from_json`).
template <class T>
  requires Reflected<T>
void from_json(std::string_view text, T& obj) {
  from_json(parse_json(text), obj);
}

}  // namespace armxfer
