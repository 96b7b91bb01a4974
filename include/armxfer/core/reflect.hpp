#pragma once
/// @file
/// @brief Generic code over Boost.Hana-reflected parameter structs: print, parse, override, compare.
///
/// A parameter struct is an ordinary aggregate with default member initializers, made visible to
/// this header either with `BOOST_HANA_DEFINE_STRUCT` inside the struct or with
/// `BOOST_HANA_ADAPT_STRUCT(armxfer::SomeParams, field1, field2, ...)` at global scope. One generic
/// piece of code then reads and writes every such struct by field name:
///
/// | field type | text form (`to_key_values`, `set_field`) | JSON form (`to_json`, `io/json.hpp`) |
/// | --- | --- | --- |
/// | `float`, `double` | shortest round-trip decimal (`std::to_chars`), `inf`, `nan` | number; non-finite as `null` |
/// | any integer type | decimal | number |
/// | `bool` | `true` / `false` (parsing also takes `1` / `0`) | `true` / `false` |
/// | `std::string` | the text itself | string |
/// | enum | its name if `reflect_enum_names(E)` is found by ADL, else the underlying integer | string or number |
/// | `std::array<scalar, N>` | elements joined by `,` (parsing takes optional `[` `]`) | array |
/// | a nested reflected struct | its fields, keys joined by `.` (`adam.lr`) | object |
///
/// An enum opts in to names by declaring, in its own namespace,
/// `constexpr auto reflect_enum_names(Mode) { return std::array{std::pair{Mode::a, std::string_view{"a"}}, ...}; }`.
///
/// Parsing is strict: the whole text must be consumed (`"1.5x"` is an error), integers must fit
/// their type, and every error is a `std::invalid_argument` that names the key and the bad value;
/// an unknown key lists the valid keys.
#include <boost/hana/accessors.hpp>
#include <boost/hana/adapt_struct.hpp>
#include <boost/hana/concept/struct.hpp>
#include <boost/hana/core/to.hpp>
#include <boost/hana/define_struct.hpp>
#include <boost/hana/first.hpp>
#include <boost/hana/for_each.hpp>
#include <boost/hana/pair.hpp>
#include <boost/hana/second.hpp>
#include <boost/hana/string.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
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
#include "armxfer/core/field_text.hpp"
#include "armxfer/core/reflected.hpp"

namespace armxfer {

/// A list of `(key, value)` text pairs, as produced by `to_key_values`.
using KeyValues = std::vector<std::pair<std::string, std::string>>;

/// Calls `f(std::string_view name, value&)` for each field of `obj`, in declaration order.
///
/// The value is a `const&` when `obj` is const. Nested structs are passed as one value; use
/// `for_each_leaf` to walk them with dotted names. A struct whose field list misses one of its
/// fields does not compile (`reflects_every_field`).
template <class T, class F>
  requires Reflected<T>
constexpr void for_each_field(T& obj, F&& f) {
  static_assert(reflects_every_field<std::remove_cv_t<T>>);
  boost::hana::for_each(boost::hana::accessors<std::remove_cv_t<T>>(), [&](auto accessor) {
    const std::string_view name{boost::hana::to<char const*>(boost::hana::first(accessor))};
    f(name, boost::hana::second(accessor)(obj));
  });
}


/// Calls `f(const std::string& key, value&)` for every non-struct field of `obj`, descending into
/// nested reflected structs; keys are dotted paths (`adam.lr`), prefixed by `prefix.` if given.
template <class T, class F>
  requires Reflected<T>
void for_each_leaf(T& obj, F&& f, std::string_view prefix = {}) {
  for_each_field(obj, [&](std::string_view name, auto& value) {
    using V = std::remove_cvref_t<decltype(value)>;
    static_assert(detail::SupportedField<V>, "armxfer reflect: unsupported field type in a reflected struct");
    if constexpr (Reflected<V>) {
      for_each_leaf(value, f, detail::join_key(prefix, name));
    } else {
      f(detail::join_key(prefix, name), value);
    }
  });
}

/// Every settable key of `obj` (dotted paths for nested structs), in declaration order.
template <class T>
  requires Reflected<T>
std::vector<std::string> field_keys(const T& obj, std::string_view prefix = {}) {
  std::vector<std::string> keys;
  for_each_leaf(obj, [&](const std::string& key, const auto&) { keys.push_back(key); }, prefix);
  return keys;
}

namespace detail {

/// Sets the field at dotted path `name` from `text`; `key` is the name shown in errors. Returns
/// false when no such field exists.
template <class T>
  requires Reflected<T>
bool try_set_field(T& obj, std::string_view name, std::string_view text, std::string_view key) {
  const std::size_t dot = name.find('.');
  const std::string_view head = name.substr(0, dot);
  const bool has_tail = dot != std::string_view::npos;
  const std::string_view tail = has_tail ? name.substr(dot + 1) : std::string_view{};
  bool found = false;
  for_each_field(obj, [&](std::string_view field, auto& value) {
    if (found || field != head) return;
    using V = std::remove_cvref_t<decltype(value)>;
    static_assert(SupportedField<V>, "armxfer reflect: unsupported field type in a reflected struct");
    if constexpr (Reflected<V>) {
      if (has_tail) found = try_set_field(value, tail, text, key);
    } else {
      if (!has_tail) {
        parse_leaf(key, text, value);
        found = true;
      }
    }
  });
  return found;
}

/// `set_field` with `display_prefix.` shown before the key in error messages.
template <class T>
  requires Reflected<T>
void set_field_shown(T& obj, std::string_view name, std::string_view text, std::string_view display_prefix) {
  const std::string key = join_key(display_prefix, name);
  if (!try_set_field(obj, name, text, key)) {
    std::string valid;
    for (const auto& k : field_keys(obj, display_prefix)) {
      if (!valid.empty()) valid += ", ";
      valid += k;
    }
    throw std::invalid_argument(concat("unknown key \"", key, "\" (value \"", text, "\"); valid keys: ", valid));
  }
}

/// Equality of two field values; NaN equals NaN.
template <class V>
bool field_value_equal(const V& a, const V& b) {
  if constexpr (std::is_floating_point_v<V>) {
    return a == b || (std::isnan(a) && std::isnan(b));
  } else if constexpr (ArrayField<V>) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!field_value_equal(a[i], b[i])) return false;
    }
    return true;
  } else {
    return a == b;
  }
}

}  // namespace detail

/// Sets the field called `name` (a dotted path for nested structs, e.g. `adam.lr`) from `text`.
///
/// Throws `std::invalid_argument` naming the key and the value when `text` does not parse
/// strictly as the field's type, and listing the valid keys when there is no such field. On a
/// throw the struct is unchanged.
template <class T>
  requires Reflected<T>
void set_field(T& obj, std::string_view name, std::string_view text) {
  detail::set_field_shown(obj, name, text, {});
}

/// Splits an override `key=value` at its first `=`; throws `std::invalid_argument` naming the
/// string when there is no `=` or the key is empty.
inline std::pair<std::string_view, std::string_view> split_override(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw std::invalid_argument(concat("malformed override \"", text, "\": expected key=value, e.g. task.eps=0.03"));
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

/// Applies every override `prefix.key=value` whose key starts with `prefix.` (all of them when
/// `prefix` is empty) to `obj`, in order, and returns how many applied.
///
/// Overrides for other prefixes are skipped. Throws `std::invalid_argument` naming the string for
/// a malformed override, and as `set_field` does (with the full `prefix.key`) for a bad value or
/// an unknown key; `obj` is then unchanged (all the overrides apply, or none).
template <class T, std::ranges::input_range R>
  requires Reflected<T> && std::convertible_to<std::ranges::range_reference_t<const R&>, std::string_view>
std::size_t apply_overrides(T& obj, std::string_view prefix, const R& overrides) {
  std::size_t applied = 0;
  T updated = obj;
  for (const auto& item : overrides) {
    const std::string_view text = item;
    const auto [key, value] = split_override(text);
    std::string_view name = key;
    if (!prefix.empty()) {
      if (key.size() <= prefix.size() || key.substr(0, prefix.size()) != prefix || key[prefix.size()] != '.') {
        continue;
      }
      name = key.substr(prefix.size() + 1);
    }
    if (name.empty()) {
      throw std::invalid_argument(concat("malformed override \"", text, "\": empty key after \"", prefix, ".\""));
    }
    detail::set_field_shown(updated, name, value, prefix);
    ++applied;
  }
  obj = std::move(updated);
  return applied;
}

/// `apply_overrides` for a braced list: `apply_overrides(p, "task", {"task.eps=0.03"})`.
template <class T>
  requires Reflected<T>
std::size_t apply_overrides(T& obj, std::string_view prefix, std::initializer_list<std::string_view> overrides) {
  return apply_overrides(obj, prefix, std::vector<std::string_view>(overrides));
}

/// Every field as `(key, text)`, in declaration order, nested structs flattened to dotted keys.
/// The text round-trips exactly through `set_field` / `from_key_values`.
template <class T>
  requires Reflected<T>
KeyValues to_key_values(const T& obj, std::string_view prefix = {}) {
  KeyValues out;
  for_each_leaf(obj, [&](const std::string& key, const auto& value) { out.emplace_back(key, detail::format_leaf(value)); },
                prefix);
  return out;
}

/// One `key=value` line per field (the form `--set` takes), nested structs flattened.
template <class T>
  requires Reflected<T>
std::string to_text(const T& obj, std::string_view prefix = {}) {
  std::string out;
  for (const auto& [key, value] : to_key_values(obj, prefix)) {
    out += key;
    out += '=';
    out += value;
    out += '\n';
  }
  return out;
}

/// Sets each `(key, text)` pair on `obj` with `set_field`; throws as `set_field` does, and then
/// `obj` is unchanged.
template <class T>
  requires Reflected<T>
void from_key_values(T& obj, const KeyValues& kvs) {
  T updated = obj;
  for (const auto& [key, value] : kvs) set_field(updated, key, value);
  obj = std::move(updated);
}

/// A default-constructed `T` with each `(key, text)` pair applied by `set_field`.
template <class T>
  requires Reflected<T>
T from_key_values(const KeyValues& kvs) {
  T obj{};
  from_key_values(obj, kvs);
  return obj;
}

/// True when every field of `a` equals the same field of `b` (recursively; NaN equals NaN).
template <class T>
  requires Reflected<T>
bool fields_equal(const T& a, const T& b) {
  static_assert(reflects_every_field<T>);
  bool equal = true;
  boost::hana::for_each(boost::hana::accessors<T>(), [&](auto accessor) {
    const auto& va = boost::hana::second(accessor)(a);
    const auto& vb = boost::hana::second(accessor)(b);
    using V = std::remove_cvref_t<decltype(va)>;
    if constexpr (Reflected<V>) {
      equal = equal && fields_equal(va, vb);
    } else {
      equal = equal && detail::field_value_equal(va, vb);
    }
  });
  return equal;
}

}  // namespace armxfer
