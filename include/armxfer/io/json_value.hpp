#pragma once
/// @file
/// @brief `JsonValue`, a read-only view of a parsed JSON document (nlohmann-json), and
/// `parse_json` / `read_json_file`, the strict parser: RFC 8259, duplicate keys and nesting deeper
/// than 512 levels refused, each refusal a `FormatError` naming the document.
#include <charconv>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_set>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "armxfer/core/error.hpp"
#include "armxfer/core/field_text.hpp"
#include "armxfer/io/binary.hpp"

namespace armxfer {

/// The JSON document type: nlohmann-json with object members kept in their order.
using Json = nlohmann::ordered_json;

/// A read-only view of one value of a parsed JSON document (it shares the document, so it stays
/// valid after `parse_json`'s result is gone). Lookups throw `FormatError` naming the key and the
/// document.
class JsonValue {
 public:
  /// Which kind of value this is.
  enum class Type {
    null,     ///< `null`
    boolean,  ///< `true` or `false`
    number,   ///< a number
    string,   ///< a string
    array,    ///< an array
    object    ///< an object
  };

  /// `null`.
  JsonValue() : JsonValue(Json(nullptr)) {}
  /// A view of `document`, named `source` in messages.
  explicit JsonValue(Json document, std::string source = "json")
      : root_(std::make_shared<const Json>(std::move(document))), node_(root_.get()),
        source_(std::make_shared<const std::string>(std::move(source))) {}

  /// The kind of value.
  [[nodiscard]] Type type() const noexcept {
    switch (node_->type()) {
      case Json::value_t::boolean: return Type::boolean;
      case Json::value_t::number_integer:
      case Json::value_t::number_unsigned:
      case Json::value_t::number_float: return Type::number;
      case Json::value_t::string: return Type::string;
      case Json::value_t::array: return Type::array;
      case Json::value_t::object: return Type::object;
      default: return Type::null;
    }
  }
  /// True for `null`.
  [[nodiscard]] bool is_null() const noexcept { return type() == Type::null; }
  /// True for `true` or `false`.
  [[nodiscard]] bool is_bool() const noexcept { return type() == Type::boolean; }
  /// True for a number.
  [[nodiscard]] bool is_number() const noexcept { return type() == Type::number; }
  /// True for a string.
  [[nodiscard]] bool is_string() const noexcept { return type() == Type::string; }
  /// True for an array.
  [[nodiscard]] bool is_array() const noexcept { return type() == Type::array; }
  /// True for an object.
  [[nodiscard]] bool is_object() const noexcept { return type() == Type::object; }

  /// Name of a type (`"number"`, ...), for messages.
  static std::string_view type_name(Type t) noexcept {
    constexpr std::string_view names[] = {"null", "boolean", "number", "string", "array", "object"};
    return names[static_cast<int>(t)];
  }

  /// The boolean; throws `FormatError` for another type.
  [[nodiscard]] bool as_bool() const {
    expect(Type::boolean);
    return node_->get<bool>();
  }
  /// The number as a double; throws `FormatError` for another type.
  [[nodiscard]] double as_double() const {
    expect(Type::number);
    return node_->get<double>();
  }
  /// The number as text: an integer's decimal digits, another number's shortest round-trip form
  /// (`"0.0025"`); throws `FormatError` for another type.
  [[nodiscard]] std::string number_text() const {
    expect(Type::number);
    if (node_->is_number_integer() && !node_->is_number_unsigned()) return std::to_string(node_->get<std::int64_t>());
    if (node_->is_number_unsigned()) return std::to_string(node_->get<std::uint64_t>());
    return detail::format_number(node_->get<double>());
  }
  /// The number as an exact integer of type `I`; throws `FormatError` for another type, a number
  /// with a fraction or an exponent, or a value out of `I`'s range.
  template <std::integral I>
  [[nodiscard]] I as_integer() const {
    expect(Type::number);
    const std::string text = number_text();
    I out{};
    const auto res = std::from_chars(text.data(), text.data() + text.size(), out);
    if (!node_->is_number_integer() || res.ec != std::errc{} || res.ptr != text.data() + text.size())
      fail(concat(text, " is not ", detail::type_description<I>()));
    return out;
  }
  /// The string; throws `FormatError` for another type.
  [[nodiscard]] const std::string& as_string() const {
    expect(Type::string);
    return node_->get_ref<const std::string&>();
  }
  /// The array's elements; throws `FormatError` for another type.
  [[nodiscard]] std::vector<JsonValue> as_array() const {
    expect(Type::array);
    std::vector<JsonValue> out;
    out.reserve(node_->size());
    for (const Json& e : *node_) out.push_back(child(e));
    return out;
  }
  /// The object's members, in order; throws `FormatError` for another type.
  [[nodiscard]] std::vector<std::pair<std::string, JsonValue>> as_object() const {
    expect(Type::object);
    std::vector<std::pair<std::string, JsonValue>> out;
    out.reserve(node_->size());
    for (const auto& [k, e] : node_->items()) out.emplace_back(k, child(e));
    return out;
  }

  /// The member called `key`, or nothing when absent; throws `FormatError` unless an object.
  [[nodiscard]] std::optional<JsonValue> find(std::string_view key) const {
    expect(Type::object);
    const auto it = node_->find(std::string(key));
    if (it == node_->end()) return std::nullopt;
    return child(*it);
  }
  /// The member called `key`; throws `FormatError` when absent or not an object.
  [[nodiscard]] JsonValue at(std::string_view key) const {
    if (auto v = find(key)) return *v;
    fail(concat("missing key \"", key, "\""));
  }
  /// Element `i` of an array; throws `FormatError` when out of range or not an array.
  [[nodiscard]] JsonValue at(std::size_t i) const {
    expect(Type::array);
    if (i >= node_->size()) fail(concat("index ", i, " out of range for an array of ", node_->size()));
    return child((*node_)[i]);
  }
  /// Number of elements (array) or members (object); 0 for anything else.
  [[nodiscard]] std::size_t size() const noexcept {
    return node_->is_array() || node_->is_object() ? node_->size() : 0;
  }
  /// The value as an nlohmann-json document (a copy).
  [[nodiscard]] Json json() const { return *node_; }

  /// Structural equality (numbers by value, object members in order).
  friend bool operator==(const JsonValue& a, const JsonValue& b) { return *a.node_ == *b.node_; }

 private:
  JsonValue child(const Json& e) const {
    JsonValue v = *this;
    v.node_ = &e;
    return v;
  }
  void expect(Type want) const {
    if (type() != want) fail(concat("expected ", type_name(want), ", got ", type_name(type())));
  }
  [[noreturn]] void fail(const std::string& why) const { throw FormatError(concat(*source_, ": ", why)); }

  std::shared_ptr<const Json> root_;
  const Json* node_;
  std::shared_ptr<const std::string> source_;
};

/// Parses one JSON document (strict RFC 8259: no comments, no trailing commas; duplicate keys and
/// nesting deeper than 512 levels are refused). Throws `FormatError("<source>: <why>")`, `why`
/// naming the line and column of a syntax error.
inline JsonValue parse_json(std::string_view text, std::string_view source = "json") {
  constexpr int max_depth = 512;
  std::vector<std::unordered_set<std::string>> keys;  // of the open objects
  const auto check = [&](int depth, Json::parse_event_t event, Json& parsed) {
    if (depth > max_depth) throw FormatError(concat(source, ": nesting deeper than ", max_depth, " levels"));
    switch (event) {
      case Json::parse_event_t::object_start: keys.emplace_back(); break;
      case Json::parse_event_t::object_end: keys.pop_back(); break;
      case Json::parse_event_t::key:
        if (!keys.back().insert(parsed.get<std::string>()).second)
          throw FormatError(concat(source, ": duplicate key \"", parsed.get<std::string>(), "\""));
        break;
      default: break;
    }
    return true;
  };
  try {
    return JsonValue(Json::parse(text.begin(), text.end(), check), std::string(source));
  } catch (const Json::exception& e) {
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 1, column 5: ...".
    std::string why = e.what();
    if (const auto p = why.find("] "); why.rfind("[json.exception.", 0) == 0 && p != std::string::npos) why = why.substr(p + 2);
    throw FormatError(concat(source, ": ", why));
  }
}

/// Reads and parses the JSON file at `path`; throws `IoError` when it cannot be read and
/// `FormatError` when it is not valid JSON.
inline JsonValue read_json_file(const std::filesystem::path& path) {
  return parse_json(read_text_file(path), path.string());
}

}  // namespace armxfer
