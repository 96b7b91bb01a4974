// Tests for armxfer/io/json.hpp: the writer's formatting and escaping, misuse checks, the strict
// parser, and reflected structs to and from JSON.
#include <armxfer/io/json.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "io_test_support.hpp"
#include "temp_dir.hpp"

using armxfer_test::invalid_argument_of;
using io_test::format_error_of;
using armxfer::JsonValue;
using armxfer::JsonWriter;
using Catch::Matchers::Contains;

namespace json_test {
struct Adam {
  double lr = 3e-4;
  float beta1 = 0.9f;
};
struct Config {
  float eps = 0.05f;
  int steps = 200;
  std::uint64_t seed = 42;
  bool verbose = false;
  std::string name = "reach";
  std::array<double, 2> links{0.5, 0.5};
  Adam adam{};
};
}  // namespace json_test

BOOST_HANA_ADAPT_STRUCT(json_test::Adam, lr, beta1);
BOOST_HANA_ADAPT_STRUCT(json_test::Config, eps, steps, seed, verbose, name, links, adam);

TEST_CASE("json: compact writer output", "[json]") {
  JsonWriter w;
  w.begin_object();
  w.field("int", -3).field("u64", std::numeric_limits<std::uint64_t>::max());
  w.field("i64", std::numeric_limits<std::int64_t>::min());
  w.field("float", 0.1f).field("double", 0.1).field("third", 1.0 / 3.0).field("big", 1e300);
  w.field("nan", std::numeric_limits<double>::quiet_NaN()).field("inf", -std::numeric_limits<float>::infinity());
  w.field("yes", true).field("none", nullptr).field("text", "x");
  w.field("opt", std::optional<int>{}).field("opt2", std::optional<int>{5});
  w.field("list", std::vector<double>{1, 2.5}).field("empty", std::vector<int>{});
  w.key("nested").begin_array().begin_object().end_object().begin_array().end_array().end_array();
  w.field("vec", Eigen::Vector3f(1, 2, 3));
  Eigen::Matrix2d m;
  m << 1, 2, 3, 4;
  w.field("mat", m);
  w.end_object();
  CHECK(w.complete());
  CHECK(w.str() ==
        R"({"int":-3,"u64":18446744073709551615,"i64":-9223372036854775808,"float":0.1,"double":0.1,)"
        R"("third":0.3333333333333333,"big":1e+300,"nan":null,"inf":null,"yes":true,"none":null,"text":"x",)"
        R"("opt":null,"opt2":5,"list":[1.0,2.5],"empty":[],"nested":[{},[]],"vec":[1.0,2.0,3.0],)"
        R"("mat":[[1.0,2.0],[3.0,4.0]]})");
}

TEST_CASE("json: strings are escaped", "[json]") {
  JsonWriter w;
  w.value(std::string("quote\" backslash\\ slash/ nl\n cr\r tab\t bs\b ff\f ctrl\x01\x1f utf8 \xC3\xA9"));
  CHECK(w.str() == "\"quote\\\" backslash\\\\ slash/ nl\\n cr\\r tab\\t bs\\b ff\\f ctrl\\u0001\\u001f utf8 \xC3\xA9\"");
  JsonWriter k;
  k.begin_object().field("a\"b", 1).end_object();
  CHECK(k.str() == R"({"a\"b":1})");
}

TEST_CASE("json: indented writer output", "[json]") {
  JsonWriter w(2);
  w.begin_object().field("a", 1).key("b").begin_array().value(1).value(2).end_array();
  w.key("c").begin_object().end_object().key("d").begin_array().end_array().end_object();
  CHECK(w.str() == "{\n  \"a\": 1,\n  \"b\": [\n    1,\n    2\n  ],\n  \"c\": {},\n  \"d\": []\n}");
}

TEST_CASE("json: writer misuse throws", "[json]") {
  {
    JsonWriter w;
    w.begin_object();
    CHECK_THROWS_AS(w.value(1), std::logic_error);  // no key
    CHECK_THROWS_AS(w.end_array(), std::logic_error);
    CHECK_THROWS_AS(w.str(), std::logic_error);  // incomplete
    w.key("a");
    CHECK_THROWS_AS(w.key("b"), std::logic_error);  // two keys in a row
    CHECK_THROWS_AS(w.end_object(), std::logic_error);  // key without value
  }
  {
    JsonWriter w;
    w.begin_array();
    CHECK_THROWS_AS(w.key("a"), std::logic_error);
    CHECK_THROWS_AS(w.end_object(), std::logic_error);
    w.end_array();
    CHECK_THROWS_AS(w.value(2), std::logic_error);  // a second top-level value
    CHECK(w.str() == "[]");
  }
  CHECK_THROWS_AS(JsonWriter(-1), std::invalid_argument);
  CHECK_THROWS_AS(JsonWriter().end_object(), std::logic_error);
}

TEST_CASE("json: writer saves atomically", "[json]") {
  io_test::TempDir dir;
  JsonWriter w;
  w.begin_object().field("ok", true).end_object();
  w.save(dir / "summary.json");
  CHECK(armxfer::read_text_file(dir / "summary.json") == "{\"ok\":true}\n");
  CHECK(dir.entries() == std::vector<std::string>{"summary.json"});
  CHECK(armxfer::read_json_file(dir / "summary.json").at("ok").as_bool());
  CHECK_THROWS_AS(armxfer::read_json_file(dir / "absent.json"), armxfer::IoError);
}

TEST_CASE("json: parser reads every value type", "[json]") {
  const JsonValue v = armxfer::parse_json(
      R"( { "n": null, "t": true, "f": false, "i": -12, "x": 2.5e-3, "big": 18446744073709551615,
            "s": "a\"b\\c\/d\n\u00e9\ud83d\ude00", "a": [1, [2, {}], []], "o": {"k": "v"} } )");
  REQUIRE(v.is_object());
  CHECK(v.size() == 9);
  CHECK(v.at("n").is_null());
  CHECK(v.at("t").as_bool());
  CHECK_FALSE(v.at("f").as_bool());
  CHECK(v.at("i").as_double() == -12.0);
  CHECK(v.at("i").as_integer<int>() == -12);
  CHECK(v.at("x").as_double() == 2.5e-3);
  CHECK(v.at("x").number_text() == "0.0025");
  CHECK(v.at("big").as_integer<std::uint64_t>() == std::numeric_limits<std::uint64_t>::max());
  CHECK(v.at("s").as_string() == "a\"b\\c/d\n\xC3\xA9\xF0\x9F\x98\x80");
  CHECK(v.at("a").size() == 3);
  CHECK(v.at("a").at(1).at(0).as_double() == 2.0);
  CHECK(v.at("a").at(1).at(1).is_object());
  CHECK(v.at("o").at("k").as_string() == "v");
  CHECK_FALSE(v.find("missing").has_value());
  CHECK_THAT(format_error_of([&] { (void)v.at("missing"); }), Contains("missing key \"missing\""));
  CHECK_THAT(format_error_of([&] { (void)v.at("s").as_double(); }), Contains("expected number, got string"));
  CHECK_THAT(format_error_of([&] { (void)v.at("x").as_integer<int>(); }), Contains("0.0025 is not an integer"));
  CHECK_THAT(format_error_of([&] { (void)v.at("i").as_integer<unsigned>(); }), Contains("-12 is not an integer"));
  CHECK(armxfer::parse_json("1e-400").as_double() == 0.0);
}

TEST_CASE("json: parser refusals name the document, line and column", "[json]") {
  struct Case {
    const char* text;
    const char* why;
  };
  const std::vector<Case> cases = {
      {"{\"a\": 1,}", "line 1, column 9: syntax error while parsing object key"},
      {"[1, 2,]", "line 1, column 7: syntax error while parsing value - unexpected ']'"},
      {"{\"a\": 1}\n// comment", "line 2, column 1"},
      {"{'a': 1}", "line 1, column 2: syntax error while parsing object key"},
      {"01", "line 1, column 2"},
      {"[1.]", "expected digit after '.'"},
      {"-", "expected digit after '-'"},
      {"1e", "after exponent"},
      {"1e999", "number overflow"},
      {"\"abc", "missing closing quote"},
      {"\"a\tb\"", "control character"},
      {"\"\\x\"", "forbidden character after backslash"},
      {"\"\\ud800\"", "must be followed by U+DC00..U+DFFF"},
      {"\"\\udc00\"", "must follow U+D800..U+DBFF"},
      {"\"\\u12g4\"", "must be followed by 4 hex digits"},
      {"{\"a\": 1, \"a\": 2}", "duplicate key \"a\""},
      {"tru", "invalid literal"},
      {"", "unexpected end of input"},
      {"{\"a\" 1}", "expected ':'"},
      {"[1 2]", "expected ']'"},
      {"[\"\xff\"]", "ill-formed UTF-8"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.text);
    CHECK_THAT(format_error_of([&] { (void)armxfer::parse_json(c.text, "cfg.json"); }),
               Contains("cfg.json:") && Contains(c.why));
  }
  // A key may repeat in different objects.
  CHECK(armxfer::parse_json(R"({"a": {"b": 1}, "b": {"b": 2}})").at("b").at("b").as_integer<int>() == 2);
  const std::string deep(1000, '[');
  CHECK_THAT(format_error_of([&] { (void)armxfer::parse_json(deep); }), Contains("nesting deeper than 512"));
}

TEST_CASE("json: write, parse, write again gives the same text", "[json]") {
  const std::string text =
      R"({"a":[1,2.5,-0.001,1e+300],"b":{"c":"x\"y\n","d":null,"e":true},"f":[],"g":{},"h":18446744073709551615})";
  const JsonValue v = armxfer::parse_json(text);
  JsonWriter w;
  w.value(v);
  CHECK(w.str() == text);
  CHECK(armxfer::parse_json(w.str()) == v);
  CHECK_FALSE(armxfer::parse_json(R"({"a":1})") == armxfer::parse_json(R"({"a":2})"));
  CHECK(JsonValue(armxfer::Json(2.5)) == armxfer::parse_json("2.5"));
  JsonWriter nan;
  nan.value(std::numeric_limits<double>::quiet_NaN());
  CHECK(armxfer::parse_json(nan.str()).is_null());
}

TEST_CASE("json: reflected structs to and from JSON", "[json]") {
  json_test::Config c;
  JsonWriter w;
  w.value(c);
  CHECK(w.str() == armxfer::to_json(c));
  CHECK(w.str() ==
        R"({"eps":0.05,"steps":200,"seed":42,"verbose":false,"name":"reach","links":[0.5,0.5],)"
        R"("adam":{"lr":0.0003,"beta1":0.9}})");

  json_test::Config d;
  d.eps = 0.1f + 0.2f;
  d.steps = -1;
  d.seed = std::numeric_limits<std::uint64_t>::max();
  d.verbose = true;
  d.name = "with \"quotes\"\n";
  d.links = {1.0 / 3.0, 1e-300};
  d.adam.lr = std::numeric_limits<double>::quiet_NaN();  // written as null, read back as NaN
  d.adam.beta1 = 0.999f;
  json_test::Config back;
  armxfer::from_json(armxfer::to_json(d), back);
  CHECK(armxfer::fields_equal(back, d));
  CHECK(back.seed == d.seed);
  CHECK(back.eps == d.eps);

  json_test::Config partial;
  armxfer::from_json(R"({"steps": 7, "adam": {"beta1": 0.5}})", partial);
  CHECK(partial.steps == 7);
  CHECK(partial.adam.beta1 == 0.5f);
  CHECK(partial.adam.lr == 3e-4);  // absent keys keep their values
  CHECK(partial.eps == 0.05f);
}

TEST_CASE("json: to_json is compact and escapes strings", "[json]") {
  json_test::Config c;
  c.name = "a\"b\\c\nd\te\x01";
  c.adam.lr = std::numeric_limits<double>::infinity();
  const std::string json = armxfer::to_json(c);
  CHECK_THAT(json, Contains(R"("name":"a\"b\\c\nd\te\u0001")"));
  CHECK_THAT(json, Contains(R"("lr":null)"));
  CHECK(json.find(' ') == std::string::npos);
}

TEST_CASE("json: documents of the earlier hand-written writer still load", "[json]") {
  // Its text exactly: shortest to_chars numbers (`3e-04`, `1e+300`, integral doubles without a
  // point), ", " and ": " in the indented form.
  json_test::Config c;
  armxfer::from_json(R"({"eps":0.05,"steps":200,"seed":42,"verbose":false,"name":"reach","links":[0.5,0.5],)"
                     R"("adam":{"lr":3e-04,"beta1":0.9}})",
                     c);
  CHECK(armxfer::fields_equal(c, json_test::Config{}));
  const JsonValue v = armxfer::parse_json("{\n  \"episodes\": 50,\n  \"success_rate\": 0.58,\n  \"steps\": [1, 2.5, 1e+300]\n}");
  CHECK(v.at("episodes").as_integer<int>() == 50);
  CHECK(v.at("success_rate").as_double() == 0.58);
  CHECK(v.at("steps").at(2).as_double() == 1e300);
}

TEST_CASE("json: from_json errors name the key", "[json]") {
  json_test::Config c;
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"bogus": 1})", c); }),
             Contains("unknown key \"bogus\"") && Contains("valid keys: eps, steps, seed, verbose, name, links, adam"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"adam": {"lr2": 1}})", c); }),
             Contains("unknown key \"adam.lr2\"") && Contains("valid keys: adam.lr, adam.beta1"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"steps": 1.5})", c); }),
             Contains("steps = \"1.5\"") && Contains("expected an integer"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"steps": "5"})", c); }),
             Contains("steps = \"5\" (JSON string)") && Contains("expected an integer"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"verbose": 1})", c); }),
             Contains("verbose = \"1\" (JSON number)") && Contains("expected true or false"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"name": 3})", c); }),
             Contains("name = \"3\"") && Contains("expected a string"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"links": [1]})", c); }),
             Contains("links") && Contains("expected an array of 2, got 1 elements"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"links": [1, "x"]})", c); }),
             Contains("links[1] = \"x\""));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"eps": 1e60})", c); }),
             Contains("eps = \"1e+60\"") && Contains("out of range"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json(R"({"adam": 1})", c); }),
             Contains("adam: expected an object, got number"));
  CHECK_THAT(invalid_argument_of([&] { armxfer::from_json("[1]", c); }), Contains("expected an object, got array"));
  // All or nothing: the good members before the bad one are not applied either.
  CHECK_THROWS_AS(armxfer::from_json(R"({"steps": 7, "adam": {"lr": 1, "x": 2}})", c), std::invalid_argument);
  CHECK(armxfer::fields_equal(c, json_test::Config{}));
}
