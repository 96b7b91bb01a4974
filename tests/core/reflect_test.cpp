// Tests for armxfer/core/reflect.hpp: field iteration, strict parsing, overrides, the key/value
// form, equality (the JSON form: tests/io/json_test.cpp).
#include "../error_message.hpp"

#include <armxfer/core/reflect.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace reflect_test {

enum class Mode { fast, careful };
constexpr auto reflect_enum_names(Mode) {
  return std::array{std::pair{Mode::fast, std::string_view{"fast"}}, std::pair{Mode::careful, std::string_view{"careful"}}};
}
enum class Level : int { low = 1, high = 7 };  // no names: read and written as its integer

struct Inner {
  double lr = 3e-4;
  int epochs = 10;
};

struct TestParams {
  float eps = 0.05f;
  double gamma = 0.99;
  int steps = 200;
  std::int64_t offset = -5;
  std::uint64_t seed = 42;
  bool flag = false;
  std::string name = "reach";
  Mode mode = Mode::fast;
  Level level = Level::low;
  std::array<float, 2> links{0.5f, 0.5f};
  Inner inner{};
};

struct Defined {
  BOOST_HANA_DEFINE_STRUCT(Defined, (int, a), (double, b));
};

}  // namespace reflect_test

namespace armxfer {
/// A parameter struct in the library's namespace, adapted at global scope as the library's are.
struct ReflectTestParams {
  double eps = 0.05;
  int horizon = 200;
};
}  // namespace armxfer

BOOST_HANA_ADAPT_STRUCT(reflect_test::Inner, lr, epochs);
BOOST_HANA_ADAPT_STRUCT(reflect_test::TestParams, eps, gamma, steps, offset, seed, flag, name, mode, level, links, inner);
BOOST_HANA_ADAPT_STRUCT(armxfer::ReflectTestParams, eps, horizon);

using armxfer::apply_overrides;
using armxfer::fields_equal;
using armxfer::set_field;
using reflect_test::TestParams;
using Catch::Matchers::Contains;
using armxfer_test::invalid_argument_of;

TEST_CASE("reflect: field counts of aggregates and of their field lists agree", "[reflect]") {
  // Every kind of field the reflection supports counts as one: scalars, strings, enums, arrays
  // and nested structs.
  STATIC_REQUIRE(armxfer::aggregate_field_count<reflect_test::Inner>() == 2);
  STATIC_REQUIRE(armxfer::aggregate_field_count<reflect_test::TestParams>() == 11);
  STATIC_REQUIRE(armxfer::reflected_field_count<reflect_test::TestParams>() == 11);
  STATIC_REQUIRE(armxfer::aggregate_field_count<reflect_test::Defined>() == 2);
  STATIC_REQUIRE(armxfer::reflects_every_field<reflect_test::TestParams>);
  STATIC_REQUIRE(armxfer::reflects_every_field<armxfer::ReflectTestParams>);
  struct Unlisted {
    int a = 0;
    std::array<double, 3> b{};
    std::string c;
  };
  STATIC_REQUIRE(armxfer::aggregate_field_count<Unlisted>() == 3);
}

TEST_CASE("reflect: Reflected concept", "[reflect]") {
  STATIC_REQUIRE(armxfer::Reflected<TestParams>);
  STATIC_REQUIRE(armxfer::Reflected<const TestParams&>);
  STATIC_REQUIRE(armxfer::Reflected<reflect_test::Defined>);
  STATIC_REQUIRE(armxfer::Reflected<armxfer::ReflectTestParams>);
  STATIC_REQUIRE_FALSE(armxfer::Reflected<int>);
  STATIC_REQUIRE_FALSE(armxfer::Reflected<std::string>);
}

TEST_CASE("reflect: for_each_field visits fields in order and by reference", "[reflect]") {
  TestParams p;
  std::vector<std::string> names;
  armxfer::for_each_field(p, [&](std::string_view name, auto& value) {
    names.emplace_back(name);
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(value)>, int>) value = 7;
  });
  CHECK(names == std::vector<std::string>{"eps", "gamma", "steps", "offset", "seed", "flag", "name", "mode", "level",
                                          "links", "inner"});
  CHECK(p.steps == 7);
  CHECK(p.inner.epochs == 10);  // nested struct passed as one value, not descended into

  const TestParams c;
  int count = 0;
  armxfer::for_each_field(c, [&](std::string_view, const auto&) { ++count; });
  CHECK(count == 11);

  CHECK(armxfer::field_keys(p) == std::vector<std::string>{"eps", "gamma", "steps", "offset", "seed", "flag", "name",
                                                           "mode", "level", "links", "inner.lr", "inner.epochs"});
  CHECK(armxfer::field_keys(p, "task").front() == "task.eps");
}

TEST_CASE("reflect: set_field parses every supported type", "[reflect]") {
  TestParams p;
  set_field(p, "eps", "0.03");
  CHECK(p.eps == 0.03f);
  set_field(p, "gamma", "1e-3");
  CHECK(p.gamma == 1e-3);
  set_field(p, "steps", "-7");
  CHECK(p.steps == -7);
  set_field(p, "offset", "-9223372036854775808");
  CHECK(p.offset == std::numeric_limits<std::int64_t>::min());
  set_field(p, "seed", "18446744073709551615");
  CHECK(p.seed == std::numeric_limits<std::uint64_t>::max());
  set_field(p, "flag", "true");
  CHECK(p.flag);
  set_field(p, "flag", "0");
  CHECK_FALSE(p.flag);
  set_field(p, "flag", "1");
  CHECK(p.flag);
  set_field(p, "flag", "false");
  CHECK_FALSE(p.flag);
  set_field(p, "name", "push, with spaces = ok");
  CHECK(p.name == "push, with spaces = ok");
  set_field(p, "mode", "careful");
  CHECK(p.mode == reflect_test::Mode::careful);
  set_field(p, "level", "7");
  CHECK(p.level == reflect_test::Level::high);
  set_field(p, "links", "0.25,0.75");
  CHECK(p.links == std::array<float, 2>{0.25f, 0.75f});
  set_field(p, "links", "[1,2]");
  CHECK(p.links == std::array<float, 2>{1.0f, 2.0f});
  set_field(p, "inner.lr", "0.125");
  CHECK(p.inner.lr == 0.125);
  set_field(p, "inner.epochs", "3");
  CHECK(p.inner.epochs == 3);
  set_field(p, "gamma", "inf");
  CHECK(std::isinf(p.gamma));

  reflect_test::Defined d;
  set_field(d, "b", "2.5");
  CHECK(d.b == 2.5);
}

TEST_CASE("reflect: set_field is strict and names the key and the value", "[reflect]") {
  TestParams p;
  const TestParams before;
  struct Case {
    const char* key;
    const char* text;
    const char* why;
  };
  const std::vector<Case> cases = {
      {"eps", "1.5x", "expected a number (float)"},
      {"eps", "", "expected a number"},
      {"eps", " 1.5", "expected a number"},
      {"eps", "1e60", "out of range"},
      {"gamma", "abc", "expected a number (double)"},
      {"steps", "3.0", "expected an integer in [-2147483648, 2147483647]"},
      {"steps", "2147483648", "out of range"},
      {"steps", "12abc", "expected an integer"},
      {"seed", "-1", "expected an integer in [0, 18446744073709551615]"},
      {"flag", "yes", "expected true, false, 1 or 0"},
      {"flag", "True", "expected true, false, 1 or 0"},
      {"mode", "slow", "expected one of: fast careful"},
      {"level", "high", "expected an integer"},
      {"links", "1,2,3", "expected 2 comma-separated values, got 3"},
      {"links", "1", "expected 2 comma-separated values, got 1"},
      {"links", "1,x", "element 1 (\"x\")"},
      {"inner.epochs", "ten", "expected an integer"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.key, c.text);
    const std::string msg = invalid_argument_of([&] { set_field(p, c.key, c.text); });
    CHECK_THAT(msg, Contains(std::string(c.key) + " = \"" + c.text + "\"") && Contains(c.why));
  }
  CHECK(fields_equal(p, before));  // no failed set changed anything (arrays included)
}

TEST_CASE("reflect: an unknown key lists the valid keys", "[reflect]") {
  TestParams p;
  for (const char* key : {"bogus", "inner", "eps.x", "inner.bogus", "Eps", ""}) {
    CAPTURE(key);
    const std::string msg = invalid_argument_of([&] { set_field(p, key, "1"); });
    CHECK_THAT(msg, Contains(std::string("unknown key \"") + key + "\"") &&
                        Contains("valid keys: eps, gamma, steps, offset, seed, flag, name, mode, level, links, "
                                 "inner.lr, inner.epochs"));
  }
}

TEST_CASE("reflect: apply_overrides applies matching prefix.key=value strings", "[reflect]") {
  TestParams p;
  const std::vector<std::string> overrides = {"task.eps=0.03", "ppo.lr=1",  "task.inner.epochs=3",
                                              "taskx.eps=1",   "task.name=a=b", "task.steps=5",
                                              "task.steps=6"};
  CHECK(apply_overrides(p, "task", overrides) == 5);
  CHECK(p.eps == 0.03f);
  CHECK(p.inner.epochs == 3);
  CHECK(p.name == "a=b");
  CHECK(p.steps == 6);  // later overrides win
  CHECK(p.gamma == 0.99);

  TestParams q;
  CHECK(apply_overrides(q, "", {"eps=0.5", "inner.lr=2"}) == 2);
  CHECK(q.eps == 0.5f);
  CHECK(q.inner.lr == 2.0);

  TestParams r;
  CHECK(apply_overrides(r, "task", {"other.eps=1", "eps=2"}) == 0);
  CHECK(fields_equal(r, TestParams{}));

  armxfer::ReflectTestParams t;
  CHECK(apply_overrides(t, "reach", {"reach.horizon=50"}) == 1);
  CHECK(t.horizon == 50);
}

TEST_CASE("reflect: apply_overrides errors name the override", "[reflect]") {
  TestParams p;
  for (const char* bad : {"task.eps", "=3", "task.=3"}) {
    CAPTURE(bad);
    const std::string msg = invalid_argument_of([&] { apply_overrides(p, "task", {bad}); });
    CHECK_THAT(msg, Contains("malformed override") && Contains(std::string("\"") + bad + "\""));
  }
  CHECK_THAT(invalid_argument_of([&] { apply_overrides(p, "task", {"task.nope=1"}); }),
             Contains("unknown key \"task.nope\"") && Contains("valid keys: task.eps, task.gamma") &&
                 Contains("task.inner.epochs"));
  CHECK_THAT(invalid_argument_of([&] { apply_overrides(p, "task", {"task.eps=abc"}); }),
             Contains("task.eps = \"abc\"") && Contains("expected a number"));
  // All or nothing: the good override before the bad one is not applied either.
  CHECK_THROWS_AS(apply_overrides(p, "task", {"task.eps=0.5", "task.steps=bad"}), std::invalid_argument);
  CHECK_THROWS_AS(apply_overrides(p, "task", {"task.eps=0.5", "oops"}), std::invalid_argument);
  CHECK_THROWS_AS(armxfer::from_key_values(p, {{"eps", "0.5"}, {"nope", "1"}}), std::invalid_argument);
  CHECK(fields_equal(p, TestParams{}));
}

TEST_CASE("reflect: to_key_values formatting", "[reflect]") {
  const TestParams p;
  // Shortest round-trip forms: 0.05f prints as 0.05, not 0.0500000007.
  CHECK(armxfer::to_text(p) ==
        "eps=0.05\ngamma=0.99\nsteps=200\noffset=-5\nseed=42\nflag=false\nname=reach\nmode=fast\nlevel=1\n"
        "links=0.5,0.5\ninner.lr=3e-04\ninner.epochs=10\n");
  const auto kv = armxfer::to_key_values(p);
  REQUIRE(kv.size() == 12);
  CHECK(kv[0].first == "eps");
  CHECK(kv[0].second == "0.05");
  CHECK(kv[10].first == "inner.lr");
  CHECK(kv[10].second == "3e-04");
  CHECK(armxfer::to_key_values(p, "task").front() == std::pair<std::string, std::string>{"task.eps", "0.05"});
  CHECK(armxfer::to_text(armxfer::ReflectTestParams{}, "reach") == "reach.eps=0.05\nreach.horizon=200\n");
}

TEST_CASE("reflect: key/value round trip is exact", "[reflect]") {
  TestParams p;
  p.eps = 0.1f + 0.2f;
  p.gamma = 1.0 / 3.0;
  p.steps = std::numeric_limits<int>::min();
  p.offset = std::numeric_limits<std::int64_t>::max();
  p.seed = 0x9E3779B97F4A7C15ull;
  p.flag = true;
  p.name = "a \"quoted\", = name";
  p.mode = reflect_test::Mode::careful;
  p.level = reflect_test::Level::high;
  p.links = {std::nextafter(1.0f, 2.0f), std::numeric_limits<float>::denorm_min()};
  p.inner.lr = std::numeric_limits<double>::quiet_NaN();
  p.inner.epochs = -1;
  const auto kv = armxfer::to_key_values(p);
  const TestParams back = armxfer::from_key_values<TestParams>(kv);
  CHECK(fields_equal(p, back));
  CHECK(back.eps == p.eps);
  CHECK(back.gamma == p.gamma);
  CHECK(back.links == p.links);
  CHECK(std::isnan(back.inner.lr));

  TestParams q;
  armxfer::from_key_values(q, {{"gamma", "0.5"}, {"inner.epochs", "2"}});
  CHECK(q.gamma == 0.5);
  CHECK(q.inner.epochs == 2);
  CHECK_THROWS_AS(armxfer::from_key_values(q, {{"nope", "1"}}), std::invalid_argument);
}

TEST_CASE("reflect: fields_equal notices a difference in any field", "[reflect]") {
  const TestParams a;
  CHECK(fields_equal(a, a));
  for (const auto& [key, value] : std::vector<std::pair<const char*, const char*>>{
           {"eps", "0.06"}, {"gamma", "0.9"}, {"steps", "1"}, {"offset", "1"}, {"seed", "1"}, {"flag", "true"},
           {"name", "x"}, {"mode", "careful"}, {"level", "7"}, {"links", "0.5,0.25"}, {"inner.lr", "1"},
           {"inner.epochs", "1"}}) {
    CAPTURE(key);
    TestParams b;
    set_field(b, key, value);
    CHECK_FALSE(fields_equal(a, b));
  }
  TestParams n1, n2;
  n1.gamma = n2.gamma = std::numeric_limits<double>::quiet_NaN();
  CHECK(fields_equal(n1, n2));
}

