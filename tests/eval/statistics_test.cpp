// Tests for armxfer/eval/statistics.hpp: bootstrap_ci's coverage, determinism, edge cases and
// refusals.
#include <armxfer/core/random.hpp>
#include <armxfer/eval/statistics.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "eval_test_support.hpp"

using armxfer::bootstrap_ci;
using armxfer::Interval;
using Catch::Matchers::Contains;
using eval_test::invalid_argument_of;

TEST_CASE("bootstrap_ci: the 95% interval covers the true mean about 95% of the time", "[statistics]") {
  // 200 samples of 10 draws from N(3, 2^2). The percentile bootstrap under-covers a little at
  // n = 10 (about 91%), so the accepted band is 88%..99%.
  constexpr double mu = 3, sigma = 2;
  armxfer::Rng rng(12345);
  int covered = 0;
  double mean_width = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> x(10);
    for (double& v : x) v = mu + sigma * rng.normal();
    const Interval iv = bootstrap_ci(x, 0.95, 2000, static_cast<std::uint64_t>(trial));
    REQUIRE(iv.n == 10);
    REQUIRE(iv.lo <= iv.mean);
    REQUIRE(iv.mean <= iv.hi);
    if (iv.lo <= mu && mu <= iv.hi) ++covered;
    mean_width += (iv.hi - iv.lo) / 200;
  }
  INFO("covered " << covered << " of 200");
  CHECK(covered >= 176);
  CHECK(covered <= 198);
  // The normal-theory width is 2 * 1.96 * sigma / sqrt(10) = 2.48; the bootstrap's is a bit less.
  CHECK(mean_width > 1.8);
  CHECK(mean_width < 2.6);
}

TEST_CASE("bootstrap_ci: the interval width matches normal theory for a large sample", "[statistics]") {
  armxfer::Rng rng(7);
  std::vector<double> x(400);
  for (double& v : x) v = rng.normal();
  double mean = 0, var = 0;
  for (double v : x) mean += v / 400;
  for (double v : x) var += (v - mean) * (v - mean) / 400;
  const Interval iv = bootstrap_ci(x, 0.9, 10000, 3);
  CHECK(iv.mean == Approx(mean).margin(1e-12));
  const double expected = 2 * 1.6449 * std::sqrt(var / 400);
  CHECK((iv.hi - iv.lo) == Approx(expected).epsilon(0.1));
  CHECK((iv.hi + iv.lo) / 2 == Approx(mean).margin(0.02));
}

TEST_CASE("bootstrap_ci: deterministic for a seed, different across seeds", "[statistics]") {
  const std::vector<double> x = {0.1, 0.5, 0.9, 0.3, 0.7, 0.2};
  const Interval a = bootstrap_ci(x, 0.95, 5000, 42);
  const Interval b = bootstrap_ci(x, 0.95, 5000, 42);
  const Interval c = bootstrap_ci(x, 0.95, 5000, 43);
  CHECK(a.mean == b.mean);
  CHECK(a.lo == b.lo);
  CHECK(a.hi == b.hi);
  CHECK((a.lo != c.lo || a.hi != c.hi));
  CHECK(a.mean == c.mean);
  CHECK(a.mean == Approx(2.7 / 6));
  // A wider confidence gives a wider interval.
  const Interval w = bootstrap_ci(x, 0.99, 5000, 42);
  CHECK(w.lo <= a.lo);
  CHECK(w.hi >= a.hi);
}

TEST_CASE("bootstrap_ci: one value and constant values give a zero-width interval", "[statistics]") {
  const std::vector<double> one = {0.75};
  const Interval a = bootstrap_ci(one);
  CHECK(a.n == 1);
  CHECK(a.mean == 0.75);
  CHECK(a.lo == 0.75);
  CHECK(a.hi == 0.75);
  const std::vector<double> same(5, -2.5);
  const Interval b = bootstrap_ci(same, 0.95, 100);
  CHECK(b.n == 5);
  CHECK(b.lo == -2.5);
  CHECK(b.hi == -2.5);
  const Interval empty;
  CHECK(std::isnan(empty.mean));
  CHECK(empty.n == 0);
}

TEST_CASE("bootstrap_ci: refusals name the argument and value", "[statistics]") {
  const std::vector<double> ok = {1, 2, 3};
  CHECK_THAT(invalid_argument_of([] { (void)bootstrap_ci(std::vector<double>{}); }), Contains("values is empty"));
  const std::vector<double> with_nan = {1, 2, std::numeric_limits<double>::quiet_NaN(), 4};
  CHECK_THAT(invalid_argument_of([&] { (void)bootstrap_ci(with_nan); }), Contains("values[2]"));
  const std::vector<double> with_inf = {std::numeric_limits<double>::infinity(), 1};
  CHECK_THAT(invalid_argument_of([&] { (void)bootstrap_ci(with_inf); }), Contains("values[0]"));
  CHECK_THAT(invalid_argument_of([&] { (void)bootstrap_ci(ok, 1.5); }), Contains("confidence = 1.5"));
  CHECK_THAT(invalid_argument_of([&] { (void)bootstrap_ci(ok, 0.0); }), Contains("confidence = 0"));
  CHECK_THAT(invalid_argument_of([&] { (void)bootstrap_ci(ok, 1.0); }), Contains("(0, 1)"));
  CHECK_THAT(invalid_argument_of([&] { (void)bootstrap_ci(ok, 0.95, 0); }), Contains("resamples = 0"));
  CHECK_THAT(invalid_argument_of([&] { (void)bootstrap_ci(ok, 0.95, -3); }), Contains("resamples = -3"));
}
