#pragma once
/// @file
/// @brief `JsonWriter`, which builds a JSON document value by value (nlohmann-json), and
/// `to_json` of a reflected struct. A `float` is written in its shortest round-trip form (`0.1f`
/// as `0.1`), NaN and infinities as `null`, invalid UTF-8 as U+FFFD.
#include <cmath>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <ranges>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "armxfer/core/error.hpp"
#include "armxfer/core/reflect.hpp"
#include "armxfer/io/binary.hpp"
#include "armxfer/io/json_value.hpp"

namespace armxfer {

namespace detail {

/// True for `std::optional<T>`.
template <class T>
struct IsOptional : std::false_type {};
/// True for `std::optional<T>`.
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

/// A dense Eigen object (matrix, array or expression).
template <class T>
concept EigenDense = std::is_base_of_v<Eigen::DenseBase<T>, T>;

/// Always false; for `static_assert` in discarded branches.
template <class>
inline constexpr bool always_false = false;

/// A number as a JSON value: non-finite as `null`, a `float` through its shortest text (so that it
/// prints as `0.1`, not as the double nearest to `0.1f`).
template <class T>
Json json_number(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) return Json(nullptr);
    if constexpr (std::is_same_v<T, float>) return Json(std::stod(format_number(v)));
    else return Json(static_cast<double>(v));
  } else if constexpr (std::is_signed_v<T>) {
    return Json(static_cast<std::int64_t>(v));
  } else {
    return Json(static_cast<std::uint64_t>(v));
  }
}

}  // namespace detail

/// Builds one JSON document, value by value: compact by default, or indented by `indent` spaces.
///
/// ```
/// JsonWriter w(2);
/// w.begin_object().field("seed", 3).field("return", 12.5).key("ci").value(std::vector{1.0, 2.0});
/// w.end_object();
/// w.save(dir / "summary.json");
/// ```
/// Misuse (a value without a key in an object, unbalanced ends, two top-level values) throws
/// `std::logic_error`.
class JsonWriter {
 public:
  /// A writer; `indent` > 0 puts each element on its own line, indented that many spaces per level.
  explicit JsonWriter(int indent = 0) : indent_(indent) {
    require(indent >= 0, "JsonWriter indent", indent, "must be >= 0");
  }

  /// Opens an object (as a value).
  JsonWriter& begin_object() {
    stack_.push_back(&insert(Json::object()));
    return *this;
  }
  /// Closes the innermost object.
  JsonWriter& end_object() { return end(true); }
  /// Opens an array (as a value).
  JsonWriter& begin_array() {
    stack_.push_back(&insert(Json::array()));
    return *this;
  }
  /// Closes the innermost array.
  JsonWriter& end_array() { return end(false); }

  /// Writes the key of the next member of the innermost object.
  JsonWriter& key(std::string_view name) {
    if (stack_.empty() || !stack_.back()->is_object() || key_) {
      throw std::logic_error(concat("JsonWriter: key(\"", name, "\") outside an object or right after another key"));
    }
    key_ = std::string(name);
    return *this;
  }

  /// Writes a value: `nullptr`, `bool`, a number (non-finite as `null`), text, an enum, a
  /// `std::optional` (empty as `null`), a reflected struct (as an object), a `JsonValue`, an Eigen
  /// vector (array) or matrix (array of rows), or a range of any of these (array).
  template <class T>
  JsonWriter& value(const T& v) {
    insert(to_json_value(v));
    return *this;
  }

  /// `key(name).value(v)`.
  template <class T>
  JsonWriter& field(std::string_view name, const T& v) {
    return key(name).value(v);
  }

  /// True once one top-level value is complete.
  [[nodiscard]] bool complete() const noexcept { return done_ && stack_.empty(); }

  /// The document; throws `std::logic_error` unless `complete()`.
  [[nodiscard]] std::string str() const {
    if (!complete()) throw std::logic_error("JsonWriter: the document is incomplete (an object or array is still open)");
    return doc_.dump(indent_ > 0 ? indent_ : -1, ' ', false, Json::error_handler_t::replace);
  }

  /// Writes the document (plus a final newline) to `path` atomically (see `write_file_atomic`).
  void save(const std::filesystem::path& path) const { write_file_atomic(path, std::string_view(str() + "\n")); }

 private:
  template <class T>
  static Json to_json_value(const T& v) {
    using V = std::remove_cvref_t<T>;
    if constexpr (std::is_same_v<V, JsonValue>) {
      return v.json();
    } else if constexpr (std::is_same_v<V, Json>) {
      return v;
    } else if constexpr (std::is_same_v<V, std::nullptr_t>) {
      return Json(nullptr);
    } else if constexpr (std::is_same_v<V, bool>) {
      return Json(v);
    } else if constexpr (std::is_enum_v<V>) {
      if constexpr (detail::NamedEnum<V>) return Json(detail::format_scalar(v));
      else return detail::json_number(static_cast<std::underlying_type_t<V>>(v));
    } else if constexpr (std::is_arithmetic_v<V>) {
      return detail::json_number(v);
    } else if constexpr (std::convertible_to<const T&, std::string_view>) {
      return Json(std::string(std::string_view(v)));
    } else if constexpr (detail::IsOptional<V>::value) {
      return v ? to_json_value(*v) : Json(nullptr);
    } else if constexpr (Reflected<V>) {
      Json o = Json::object();
      for_each_field(v, [&](std::string_view name, const auto& f) { o[std::string(name)] = to_json_value(f); });
      return o;
    } else if constexpr (detail::EigenDense<V>) {
      const typename V::PlainObject m = v;
      Json a = Json::array();
      if (m.rows() == 1 || m.cols() == 1) {
        for (Eigen::Index i = 0; i < m.size(); ++i) a.push_back(to_json_value(m(i)));
      } else {
        for (Eigen::Index i = 0; i < m.rows(); ++i) {
          Json row = Json::array();
          for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(to_json_value(m(i, j)));
          a.push_back(std::move(row));
        }
      }
      return a;
    } else if constexpr (std::ranges::input_range<const V&>) {
      Json a = Json::array();
      for (const auto& e : v) a.push_back(to_json_value(e));
      return a;
    } else {
      static_assert(detail::always_false<V>, "JsonWriter::value: unsupported type");
    }
  }

  // Places `v` where the next value goes and returns it there.
  Json& insert(Json v) {
    if (stack_.empty()) {
      if (done_) throw std::logic_error("JsonWriter: a document holds exactly one top-level value");
      doc_ = std::move(v);
      done_ = true;
      return doc_;
    }
    Json& top = *stack_.back();
    if (top.is_object()) {
      if (!key_) throw std::logic_error("JsonWriter: a value inside an object needs key() first");
      Json& slot = top[*key_];
      key_.reset();
      slot = std::move(v);
      return slot;
    }
    top.push_back(std::move(v));
    return top.back();
  }

  JsonWriter& end(bool object) {
    if (stack_.empty() || stack_.back()->is_object() != object || key_) {
      throw std::logic_error(object ? "JsonWriter: end_object() without a matching begin_object() or after a bare key"
                                    : "JsonWriter: end_array() without a matching begin_array()");
    }
    stack_.pop_back();
    return *this;
  }

  int indent_ = 0;
  Json doc_;
  std::vector<Json*> stack_;  // the open objects and arrays, innermost last
  std::optional<std::string> key_;
  bool done_ = false;
};

/// The reflected struct `obj` as one compact JSON object (`{"eps":0.05,"name":"x"}`), nested
/// structs as objects; NaN and infinities as `null` (`from_json` reads them back as NaN).
template <class T>
  requires Reflected<T>
std::string to_json(const T& obj) {
  JsonWriter w;
  w.value(obj);
  return w.str();
}

}  // namespace armxfer
