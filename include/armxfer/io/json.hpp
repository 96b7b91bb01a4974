#pragma once
/// @file
/// @brief A small JSON writer and reader (RFC 8259), and reflected structs to and from JSON.
///
/// `JsonWriter` builds a document value by value; numbers use the shortest round-trip form
/// (`std::to_chars`), NaN and infinities become `null`, strings are escaped. `parse_json` reads a
/// document into a `JsonValue` tree (numbers keep their source text, so 64-bit integers read back
/// exactly). `from_json` sets a reflected parameter struct from an object, by field name.
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <ranges>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "armxfer/core/error.hpp"
#include "armxfer/core/reflect.hpp"
#include "armxfer/io/binary.hpp"

namespace armxfer {

/// A parsed JSON value: null, boolean, number, string, array or object (members in source order).
class JsonValue {
 public:
  /// The elements of an array.
  using Array = std::vector<JsonValue>;
  /// The members of an object, in order.
  using Object = std::vector<std::pair<std::string, JsonValue>>;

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
  JsonValue() noexcept = default;
  /// `null`.
  JsonValue(std::nullptr_t) noexcept {}  // NOLINT(google-explicit-constructor)
  /// `true` or `false`.
  explicit JsonValue(bool b) : v_(b) {}
  /// A number (a non-finite one becomes `null`).
  template <class T>
    requires(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
  explicit JsonValue(T number) {
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(number)) return;
    }
    v_ = Number{static_cast<double>(number), detail::format_number(number)};
  }
  /// A string.
  explicit JsonValue(std::string s) : v_(std::move(s)) {}
  /// A string.
  explicit JsonValue(const char* s) : v_(std::string(s)) {}
  /// A string.
  explicit JsonValue(std::string_view s) : v_(std::string(s)) {}
  /// An array.
  explicit JsonValue(Array a) : v_(std::move(a)) {}
  /// An object.
  explicit JsonValue(Object o) : v_(std::move(o)) {}

  /// A number from its JSON text (which must be a valid JSON number with a finite value `value`).
  static JsonValue number(double value, std::string text) {
    JsonValue v;
    v.v_ = Number{value, std::move(text)};
    return v;
  }

  /// Which kind of value this is.
  [[nodiscard]] Type type() const noexcept { return static_cast<Type>(v_.index()); }
  /// True for `null`.
  [[nodiscard]] bool is_null() const noexcept { return type() == Type::null; }
  /// True for `true` / `false`.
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
  [[nodiscard]] bool as_bool() const { return get<bool>(Type::boolean); }
  /// The number as a double; throws `FormatError` for another type.
  [[nodiscard]] double as_double() const { return get<Number>(Type::number).value; }
  /// The number's JSON text (`"1e-05"`); throws `FormatError` for another type.
  [[nodiscard]] const std::string& number_text() const { return get<Number>(Type::number).text; }
  /// The number as an exact integer of type `I`; throws `FormatError` for another type, a
  /// fraction or exponent, or a value out of `I`'s range.
  template <std::integral I>
  [[nodiscard]] I as_integer() const {
    const std::string& text = number_text();
    I out{};
    const auto res = std::from_chars(text.data(), text.data() + text.size(), out);
    if (res.ec != std::errc{} || res.ptr != text.data() + text.size()) {
      throw FormatError(concat("json: ", text, " is not ", detail::type_description<I>()));
    }
    return out;
  }
  /// The string; throws `FormatError` for another type.
  [[nodiscard]] const std::string& as_string() const { return get<std::string>(Type::string); }
  /// The array's elements; throws `FormatError` for another type.
  [[nodiscard]] const Array& as_array() const { return get<Array>(Type::array); }
  /// The object's members; throws `FormatError` for another type.
  [[nodiscard]] const Object& as_object() const { return get<Object>(Type::object); }
  /// The array's elements, to modify; throws `FormatError` for another type.
  [[nodiscard]] Array& as_array() { return const_cast<Array&>(std::as_const(*this).as_array()); }
  /// The object's members, to modify; throws `FormatError` for another type.
  [[nodiscard]] Object& as_object() { return const_cast<Object&>(std::as_const(*this).as_object()); }

  /// The member called `key`, or null when absent; throws `FormatError` unless an object.
  [[nodiscard]] const JsonValue* find(std::string_view key) const {
    for (const auto& [k, v] : as_object()) {
      if (k == key) return &v;
    }
    return nullptr;
  }
  /// The member called `key`; throws `FormatError` when absent or not an object.
  [[nodiscard]] const JsonValue& at(std::string_view key) const {
    if (const JsonValue* v = find(key)) return *v;
    throw FormatError(concat("json: missing key \"", key, "\""));
  }
  /// Element `i` of an array; throws `FormatError` when out of range or not an array.
  [[nodiscard]] const JsonValue& at(std::size_t i) const {
    const Array& a = as_array();
    if (i >= a.size()) throw FormatError(concat("json: index ", i, " out of range for an array of ", a.size()));
    return a[i];
  }
  /// Number of elements (array) or members (object); 0 for anything else.
  [[nodiscard]] std::size_t size() const noexcept {
    if (const auto* a = std::get_if<Array>(&v_)) return a->size();
    if (const auto* o = std::get_if<Object>(&v_)) return o->size();
    return 0;
  }

  /// Structural equality (numbers by value, object members in order).
  friend bool operator==(const JsonValue& a, const JsonValue& b) { return a.v_ == b.v_; }

 private:
  struct Number {
    double value = 0.0;
    std::string text;
    friend bool operator==(const Number& a, const Number& b) { return a.value == b.value; }
  };

  template <class T>
  const T& get(Type want) const {
    if (const T* p = std::get_if<T>(&v_)) return *p;
    throw FormatError(concat("json: expected ", type_name(want), ", got ", type_name(type())));
  }

  std::variant<std::monostate, bool, Number, std::string, Array, Object> v_;
};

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

}  // namespace detail

/// Writes one JSON document, value by value: compact by default, or indented by `indent` spaces.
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
    before_value();
    out_ += '{';
    stack_.push_back(Frame{true});
    return *this;
  }
  /// Closes the innermost object.
  JsonWriter& end_object() { return end(true); }
  /// Opens an array (as a value).
  JsonWriter& begin_array() {
    before_value();
    out_ += '[';
    stack_.push_back(Frame{false});
    return *this;
  }
  /// Closes the innermost array.
  JsonWriter& end_array() { return end(false); }

  /// Writes the key of the next member of the innermost object.
  JsonWriter& key(std::string_view name) {
    if (stack_.empty() || !stack_.back().object || stack_.back().key_pending) {
      throw std::logic_error(concat("JsonWriter: key(\"", name, "\") outside an object or right after another key"));
    }
    Frame& f = stack_.back();
    if (!f.empty) out_ += ',';
    f.empty = false;
    newline();
    out_ += detail::json_quote(name);
    out_ += indent_ > 0 ? ": " : ":";
    f.key_pending = true;
    return *this;
  }

  /// Writes a value: `nullptr`, `bool`, a number (non-finite as `null`), text, an enum, a
  /// `std::optional` (empty as `null`), a reflected struct (as an object), a `JsonValue`, an Eigen
  /// vector (array) or matrix (array of rows), or a range of any of these (array).
  template <class T>
  JsonWriter& value(const T& v) {
    using V = std::remove_cvref_t<T>;
    if constexpr (std::is_same_v<V, JsonValue>) {
      write_tree(v);
    } else if constexpr (std::is_same_v<V, std::nullptr_t>) {
      scalar("null");
    } else if constexpr (std::is_same_v<V, bool>) {
      scalar(v ? "true" : "false");
    } else if constexpr (std::is_arithmetic_v<V> || std::is_enum_v<V>) {
      scalar(detail::json_scalar(v));
    } else if constexpr (std::convertible_to<const T&, std::string_view>) {
      scalar(detail::json_quote(std::string_view(v)));
    } else if constexpr (detail::IsOptional<V>::value) {
      if (v) {
        value(*v);
      } else {
        scalar("null");
      }
    } else if constexpr (Reflected<V>) {
      begin_object();
      for_each_field(v, [&](std::string_view name, const auto& field) { key(name).value(field); });
      end_object();
    } else if constexpr (detail::EigenDense<V>) {
      const typename V::PlainObject m = v;
      begin_array();
      if (m.rows() == 1 || m.cols() == 1) {
        for (Eigen::Index i = 0; i < m.size(); ++i) value(m(i));
      } else {
        for (Eigen::Index i = 0; i < m.rows(); ++i) {
          begin_array();
          for (Eigen::Index j = 0; j < m.cols(); ++j) value(m(i, j));
          end_array();
        }
      }
      end_array();
    } else if constexpr (std::ranges::input_range<const V&>) {
      begin_array();
      for (const auto& e : v) value(e);
      end_array();
    } else {
      static_assert(detail::always_false<V>, "JsonWriter::value: unsupported type");
    }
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
  [[nodiscard]] const std::string& str() const {
    if (!complete()) throw std::logic_error("JsonWriter: the document is incomplete (an object or array is still open)");
    return out_;
  }

  /// Writes the document (plus a final newline) to `path` atomically (see `write_file_atomic`).
  void save(const std::filesystem::path& path) const { write_file_atomic(path, std::string_view(str() + "\n")); }

 private:
  struct Frame {
    bool object = false;
    bool empty = true;
    bool key_pending = false;
  };

  void newline() {
    if (indent_ > 0) {
      out_ += '\n';
      out_.append(static_cast<std::size_t>(indent_) * stack_.size(), ' ');
    }
  }

  void before_value() {
    if (stack_.empty()) {
      if (done_) throw std::logic_error("JsonWriter: a document holds exactly one top-level value");
      return;
    }
    Frame& f = stack_.back();
    if (f.object) {
      if (!f.key_pending) throw std::logic_error("JsonWriter: a value inside an object needs key() first");
      f.key_pending = false;
    } else {
      if (!f.empty) out_ += ',';
      f.empty = false;
      newline();
    }
  }

  void after_value() {
    if (stack_.empty()) done_ = true;
  }

  void scalar(std::string_view text) {
    before_value();
    out_ += text;
    after_value();
  }

  JsonWriter& end(bool object) {
    if (stack_.empty() || stack_.back().object != object || stack_.back().key_pending) {
      throw std::logic_error(object ? "JsonWriter: end_object() without a matching begin_object() or after a bare key"
                                    : "JsonWriter: end_array() without a matching begin_array()");
    }
    const bool empty = stack_.back().empty;
    stack_.pop_back();
    if (!empty) newline();
    out_ += object ? '}' : ']';
    after_value();
    return *this;
  }

  void write_tree(const JsonValue& v) {
    switch (v.type()) {
      case JsonValue::Type::null: scalar("null"); break;
      case JsonValue::Type::boolean: scalar(v.as_bool() ? "true" : "false"); break;
      case JsonValue::Type::number: scalar(v.number_text()); break;
      case JsonValue::Type::string: scalar(detail::json_quote(v.as_string())); break;
      case JsonValue::Type::array:
        begin_array();
        for (const auto& e : v.as_array()) write_tree(e);
        end_array();
        break;
      case JsonValue::Type::object:
        begin_object();
        for (const auto& [k, e] : v.as_object()) {
          key(k);
          write_tree(e);
        }
        end_object();
        break;
    }
  }

  int indent_ = 0;
  std::vector<Frame> stack_;
  std::string out_;
  bool done_ = false;
};

namespace detail {

/// Recursive-descent parser behind `parse_json`.
class JsonParser {
 public:
  /// A parser over `text`; `source` starts error messages.
  JsonParser(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  /// Parses the whole text as one value.
  JsonValue parse_document() {
    skip_ws();
    JsonValue v = parse_value(0);
    skip_ws();
    if (pos_ != text_.size()) fail("unexpected text after the JSON value");
    return v;
  }

 private:
  static constexpr int max_depth = 512;

  [[noreturn]] void fail(std::string_view why) const {
    std::size_t line = 1;
    std::size_t col = 1;
    for (std::size_t i = 0; i < pos_ && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    throw FormatError(concat(source_, ":", line, ":", col, ": ", why));
  }

  void skip_ws() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }

  void expect(char c) {
    if (pos_ >= text_.size()) fail(concat("unexpected end of input, expected '", c, "'"));
    if (text_[pos_] != c) fail(concat("expected '", c, "', found '", text_[pos_], "'"));
    ++pos_;
  }

  JsonValue parse_value(int depth) {
    if (depth > max_depth) fail(concat("nesting deeper than ", max_depth, " levels"));
    if (pos_ >= text_.size()) fail("unexpected end of input, expected a value");
    const char c = text_[pos_];
    switch (c) {
      case '{': return parse_object(depth);
      case '[': return parse_array(depth);
      case '"': return JsonValue(parse_string());
      case 't': literal("true"); return JsonValue(true);
      case 'f': literal("false"); return JsonValue(false);
      case 'n': literal("null"); return JsonValue();
      default:
        if (c == '-' || (c >= '0' && c <= '9')) return parse_number();
        fail(concat("unexpected character '", c, "', expected a value"));
    }
  }

  void literal(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) fail(concat("invalid literal, expected ", word));
    pos_ += word.size();
  }

  JsonValue parse_object(int depth) {
    expect('{');
    JsonValue::Object members;
    skip_ws();
    if (pos_ < text_.size() && text_[pos_] == '}') {
      ++pos_;
      return JsonValue(std::move(members));
    }
    while (true) {
      skip_ws();
      if (pos_ >= text_.size() || text_[pos_] != '"') fail("expected a string key");
      const std::size_t key_pos = pos_;
      std::string key = parse_string();
      for (const auto& m : members) {
        if (m.first == key) {
          pos_ = key_pos;
          fail(concat("duplicate key \"", key, "\""));
        }
      }
      skip_ws();
      expect(':');
      skip_ws();
      members.emplace_back(std::move(key), parse_value(depth + 1));
      skip_ws();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      expect('}');
      return JsonValue(std::move(members));
    }
  }

  JsonValue parse_array(int depth) {
    expect('[');
    JsonValue::Array elements;
    skip_ws();
    if (pos_ < text_.size() && text_[pos_] == ']') {
      ++pos_;
      return JsonValue(std::move(elements));
    }
    while (true) {
      skip_ws();
      elements.push_back(parse_value(depth + 1));
      skip_ws();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      expect(']');
      return JsonValue(std::move(elements));
    }
  }

  unsigned hex4() {
    if (pos_ + 4 > text_.size()) fail("truncated \\u escape");
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = text_[pos_++];
      v <<= 4;
      if (h >= '0' && h <= '9') {
        v |= static_cast<unsigned>(h - '0');
      } else if (h >= 'a' && h <= 'f') {
        v |= static_cast<unsigned>(h - 'a' + 10);
      } else if (h >= 'A' && h <= 'F') {
        v |= static_cast<unsigned>(h - 'A' + 10);
      } else {
        --pos_;
        fail("invalid hex digit in \\u escape");
      }
    }
    return v;
  }

  static void append_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::string parse_string() {
    expect('"');
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail("unterminated string");
      const char c = text_[pos_];
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string (must be escaped)");
      if (c != '\\') {
        out += c;
        ++pos_;
        continue;
      }
      ++pos_;
      if (pos_ >= text_.size()) fail("unterminated escape");
      const char e = text_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            if (text_.substr(pos_, 2) != "\\u") fail("high surrogate not followed by a low surrogate");
            pos_ += 2;
            const unsigned lo = hex4();
            if (lo < 0xDC00 || lo > 0xDFFF) fail("high surrogate not followed by a low surrogate");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            fail("lone low surrogate in \\u escape");
          }
          append_utf8(out, cp);
          break;
        }
        default:
          --pos_;
          fail(concat("invalid escape \\", e));
      }
    }
  }

  JsonValue parse_number() {
    const std::size_t start = pos_;
    auto digits = [&] {
      const std::size_t from = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ - from;
    };
    if (text_[pos_] == '-') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '0') {
      ++pos_;
    } else if (digits() == 0) {
      fail("invalid number: expected a digit");
    }
    bool negative_exponent = false;
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      if (digits() == 0) fail("invalid number: expected a digit after '.'");
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) negative_exponent = text_[pos_++] == '-';
      if (digits() == 0) fail("invalid number: expected a digit in the exponent");
    }
    const std::string_view text = text_.substr(start, pos_ - start);
    double value = 0.0;
    const auto res = std::from_chars(text.data(), text.data() + text.size(), value);
    if (res.ec == std::errc::result_out_of_range) {
      if (!negative_exponent) {
        pos_ = start;
        fail(concat("number ", text, " is out of range for a double"));
      }
      value = text.front() == '-' ? -0.0 : 0.0;  // underflow
    } else if (res.ec != std::errc{} || res.ptr != text.data() + text.size()) {
      pos_ = start;
      fail(concat("invalid number ", text));
    }
    return JsonValue::number(value, std::string(text));
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
};

}  // namespace detail

/// Parses one JSON document (strict RFC 8259: no comments, no trailing commas; duplicate keys
/// are refused). Throws `FormatError("<source>:<line>:<column>: <why>")`.
inline JsonValue parse_json(std::string_view text, std::string_view source = "json") {
  return detail::JsonParser(text, source).parse_document();
}

/// Reads and parses the JSON file at `path`; throws `IoError` when it cannot be read and
/// `FormatError` when it is not valid JSON.
inline JsonValue read_json_file(const std::filesystem::path& path) {
  return parse_json(read_text_file(path), path.string());
}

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
