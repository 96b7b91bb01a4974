#pragma once
/// @file
/// @brief `Reflected`: a struct whose fields Boost.Hana enumerates; the number of fields of an
/// aggregate, counted at compile time; and the check that a reflected struct's field list
/// (`BOOST_HANA_ADAPT_STRUCT`) names every one of them.
///
/// `aggregate_field_count<T>()` is the largest n for which `T{x_1, ..., x_n}` compiles with
/// arguments convertible to anything: one per field, in declaration order. It needs an aggregate
/// without base classes and with no C-array members (the reflected parameter structs are such).
#include <boost/hana/accessors.hpp>
#include <boost/hana/concept/struct.hpp>
#include <boost/hana/length.hpp>

#include <cstddef>
#include <type_traits>
#include <utility>

namespace armxfer {

/// A type whose fields Boost.Hana can enumerate (`BOOST_HANA_DEFINE_STRUCT` or
/// `BOOST_HANA_ADAPT_STRUCT`); cv- and reference-qualifiers are ignored.
template <class T>
concept Reflected = boost::hana::Struct<std::remove_cvref_t<T>>::value;

namespace detail {

/// An argument that converts to any field type (declared only: used in unevaluated contexts).
struct AnyField {
  template <class U>
  constexpr operator U() const noexcept;  // NOLINT(google-explicit-constructor)
};

template <std::size_t>
using AnyFieldAt = AnyField;

template <class T, std::size_t... I>
constexpr bool brace_initializable(std::index_sequence<I...>) noexcept {
  return requires { T{AnyFieldAt<I>{}...}; };
}

/// The diagnostic of a reflected struct whose field list names `Listed` of its `Declared` fields.
template <class T, std::size_t Listed, std::size_t Declared>
struct ReflectedFieldListNamesEveryField {
  static_assert(Listed == Declared,
                "the BOOST_HANA_ADAPT_STRUCT list of T (Listed names) does not name every field of T (Declared "
                "fields): add the missing field, or it is silently left out of printing, parsing, overrides, "
                "JSON and the stage cache keys");
  static constexpr bool value = Listed == Declared;
};

}  // namespace detail

/// The number of fields of aggregate `T` (see this file's description).
template <class T, std::size_t N = 0>
[[nodiscard]] consteval std::size_t aggregate_field_count() noexcept {
  static_assert(std::is_aggregate_v<T>, "aggregate_field_count<T>: T must be an aggregate");
  if constexpr (detail::brace_initializable<T>(std::make_index_sequence<N + 1>{})) {
    return aggregate_field_count<T, N + 1>();
  } else {
    return N;
  }
}

/// The number of fields a reflected struct's field list names.
template <class T>
[[nodiscard]] consteval std::size_t reflected_field_count() noexcept {
  return decltype(boost::hana::length(boost::hana::accessors<T>()))::value;
}

/// True when the field list of reflected aggregate `T` names all of its fields; otherwise a
/// compile error (`detail::ReflectedFieldListNamesEveryField<T, Listed, Declared>`) names both
/// counts.
template <class T>
inline constexpr bool reflects_every_field =
    detail::ReflectedFieldListNamesEveryField<T, reflected_field_count<T>(), aggregate_field_count<T>()>::value;

}  // namespace armxfer
