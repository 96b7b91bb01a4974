// Tests for armxfer/eval/curves.hpp: resample's interpolation and hold, linear_grid, curve_band
// on synthetic seeds with known answers, and the refusals.
#include <armxfer/eval/curves.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "eval_test_support.hpp"

using armxfer::Band;
using armxfer::Curve;
using armxfer::curve_band;
using armxfer::linear_grid;
using armxfer::resample;
using Catch::Matchers::Contains;
using eval_test::invalid_argument_of;

TEST_CASE("resample: piecewise linear inside, held constant outside", "[curves]") {
  const Curve c{{0, 10, 20}, {0, 1, 3}};
  const std::vector<double> grid = {-5, 0, 5, 10, 15, 20, 25, 12.5};
  const std::vector<double> got = resample(c, grid);
  const std::vector<double> want = {0, 0, 0.5, 1, 2, 3, 3, 1.5};
  REQUIRE(got.size() == want.size());
  for (std::size_t i = 0; i < want.size(); ++i) CHECK(got[i] == Approx(want[i]).margin(1e-12));
  // One point: constant everywhere.
  const Curve one{{100}, {7}};
  CHECK(resample(one, grid) == std::vector<double>(grid.size(), 7.0));
  // Repeated step: a jump; the last repeated value counts at the step itself.
  const Curve jump{{0, 10, 10, 20}, {0, 0, 5, 5}};
  const std::vector<double> g2 = {5, 10, 15};
  CHECK(resample(jump, g2) == std::vector<double>{0, 5, 5});
  CHECK(resample(c, std::vector<double>{}).empty());
}

TEST_CASE("resample: refusals say what is wrong", "[curves]") {
  const std::vector<double> grid = {0, 1};
  CHECK_THAT(invalid_argument_of([&] { (void)resample(Curve{{0, 1, 2}, {0, 1}}, grid); }),
             Contains("3 steps but 2 values"));
  CHECK_THAT(invalid_argument_of([&] { (void)resample(Curve{}, grid); }), Contains("empty"));
  CHECK_THAT(invalid_argument_of([&] { (void)resample(Curve{{0, 5, 3}, {0, 1, 2}}, grid); }),
             Contains("steps[2] = 3 < steps[1] = 5"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(invalid_argument_of([&] { (void)resample(Curve{{0, nan}, {0, 1}}, grid); }), Contains("steps[1]"));
  CHECK_THAT(invalid_argument_of([&] { (void)resample(Curve{{0, 1}, {nan, 1}}, grid); }), Contains("values[0]"));
  const std::vector<double> bad_grid = {0, nan};
  CHECK_THAT(invalid_argument_of([&] { (void)resample(Curve{{0, 1}, {0, 1}}, bad_grid); }), Contains("grid[1]"));
}

TEST_CASE("linear_grid: evenly spaced, both ends exact", "[curves]") {
  CHECK(linear_grid(0, 100, 5) == std::vector<double>{0, 25, 50, 75, 100});
  const auto g = linear_grid(0.1, 0.7, 7);
  REQUIRE(g.size() == 7);
  CHECK(g.front() == 0.1);
  CHECK(g.back() == 0.7);
  CHECK(g[3] == Approx(0.4));
  CHECK(linear_grid(3, 3, 1) == std::vector<double>{3});
  CHECK_THAT(invalid_argument_of([] { (void)linear_grid(0, 1, 0); }), Contains("points = 0"));
  CHECK_THAT(invalid_argument_of([] { (void)linear_grid(0, 1, 1); }), Contains("points = 1"));
  CHECK_THAT(invalid_argument_of([] { (void)linear_grid(1, 0, 3); }), Contains("hi = 0"));
  CHECK_THAT(invalid_argument_of([] { (void)linear_grid(std::nan(""), 1, 3); }), Contains("lo"));
}

TEST_CASE("curve_band: mean and interval across seeds evaluated at different steps", "[curves]") {
  // Seed k's curve is 10 * step / 1000 + offset_k, sampled on its own steps; the offsets are
  // symmetric, so the mean across seeds is exactly the line and every interval lies within the
  // offsets' range.
  const std::vector<double> offsets = {-2, -1, 0, 1, 2};
  std::vector<Curve> seeds;
  for (std::size_t k = 0; k < offsets.size(); ++k) {
    Curve c;
    for (double s = static_cast<double>(k) * 7; s <= 1000; s += 50 + static_cast<double>(k)) {
      c.steps.push_back(s);
      c.values.push_back(10 * s / 1000 + offsets[k]);
    }
    c.steps.push_back(1000);
    c.values.push_back(10 + offsets[k]);
    seeds.push_back(c);
  }
  const auto grid = linear_grid(100, 1000, 10);
  const Band band = curve_band(seeds, grid, 0.95, 2000, 9);
  REQUIRE(band.steps == grid);
  REQUIRE(band.mean.size() == grid.size());
  REQUIRE(band.lo.size() == grid.size());
  REQUIRE(band.hi.size() == grid.size());
  for (std::size_t j = 0; j < grid.size(); ++j) {
    CHECK(band.mean[j] == Approx(10 * grid[j] / 1000).margin(1e-9));
    CHECK(band.lo[j] < band.mean[j]);
    CHECK(band.hi[j] > band.mean[j]);
    CHECK(band.lo[j] >= band.mean[j] - 2 - 1e-9);
    CHECK(band.hi[j] <= band.mean[j] + 2 + 1e-9);
  }
  // Deterministic for a seed.
  const Band again = curve_band(seeds, grid, 0.95, 2000, 9);
  CHECK(again.lo == band.lo);
  CHECK(again.hi == band.hi);
  // Identical seeds: zero width.
  const std::vector<Curve> same(3, Curve{{0, 1000}, {0, 1}});
  const Band flat = curve_band(same, grid);
  for (std::size_t j = 0; j < grid.size(); ++j) {
    CHECK(flat.lo[j] == Approx(flat.mean[j]));
    CHECK(flat.hi[j] == Approx(flat.mean[j]));
  }
}

TEST_CASE("curve_band: refusals name the seed and argument", "[curves]") {
  const std::vector<Curve> seeds = {Curve{{0, 1}, {0, 1}}, Curve{{0, 1}, {0}}};
  const std::vector<double> grid = {0, 0.5};
  CHECK_THAT(invalid_argument_of([&] { (void)curve_band(seeds, grid); }), Contains("seeds[1]"));
  CHECK_THAT(invalid_argument_of([&] { (void)curve_band(std::vector<Curve>{}, grid); }), Contains("seeds is empty"));
  const std::vector<Curve> good = {Curve{{0, 1}, {0, 1}}};
  CHECK_THAT(invalid_argument_of([&] { (void)curve_band(good, std::vector<double>{}); }), Contains("grid is empty"));
  CHECK_THAT(invalid_argument_of([&] { (void)curve_band(good, grid, 2.0); }), Contains("confidence = 2"));
  CHECK_THAT(invalid_argument_of([&] { (void)curve_band(good, grid, 0.9, 0); }), Contains("resamples = 0"));
}
