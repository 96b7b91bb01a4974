// Tests for armxfer/eval/transfer_metrics.hpp on hand-built curves with hand-computed answers.
#include <armxfer/eval/transfer_metrics.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "eval_test_support.hpp"

using armxfer::Curve;
using armxfer::MetricOptions;
using armxfer::normalized_score;
using armxfer::time_to_threshold;
using armxfer::transfer_metrics;
using armxfer::TransferMetrics;
using Catch::Matchers::Contains;
using eval_test::invalid_argument_of;

namespace {
// transfer: 2, 4, 8, 8 at steps 0, 100, 200, 300; scratch: 0, 2, 4, 6.
// Areas over [0, 300] (trapezoids): transfer 300 + 600 + 800 = 1700; scratch 100 + 300 + 500 = 900.
const Curve transfer{{0, 100, 200, 300}, {2, 4, 8, 8}};
const Curve scratch{{0, 100, 200, 300}, {0, 2, 4, 6}};
}  // namespace

TEST_CASE("transfer_metrics: jumpstart, asymptotic, total reward, ratio, time to threshold", "[transfer_metrics]") {
  const TransferMetrics m = transfer_metrics(transfer, scratch, MetricOptions{.threshold = 6, .alignment_steps = 1000});
  CHECK(m.jumpstart == Approx(2));
  CHECK(m.asymptotic == Approx(8));
  CHECK(m.total_reward == Approx(1700.0 / 300));
  CHECK(m.transfer_ratio == Approx((1700.0 - 900) / 900));
  // 6 is reached between (100, 4) and (200, 8): 100 + (6 - 4) / (8 - 4) * 100 = 150.
  CHECK(m.time_to_threshold == Approx(150));
  CHECK(m.time_to_threshold_with_alignment == Approx(1150));
}

TEST_CASE("transfer_metrics: the floor, tail points and horizon", "[transfer_metrics]") {
  // Floor 1: areas above it are 1700 - 300 = 1400 and 900 - 300 = 600; ratio 800 / 600.
  const TransferMetrics f = transfer_metrics(transfer, scratch, MetricOptions{.threshold = 6, .floor = 1});
  CHECK(f.transfer_ratio == Approx(800.0 / 600));
  CHECK(f.total_reward == Approx(1700.0 / 300));  // total reward is not relative to the floor
  const TransferMetrics t3 = transfer_metrics(transfer, scratch, MetricOptions{.threshold = 6, .tail_points = 3});
  CHECK(t3.asymptotic == Approx((4.0 + 8 + 8) / 3));
  // Horizon 150: transfer area 300 + (4 + 6) / 2 * 50 = 550; scratch 100 + (2 + 3) / 2 * 50 = 225.
  const TransferMetrics h = transfer_metrics(transfer, scratch, MetricOptions{.threshold = 6, .horizon = 150});
  CHECK(h.total_reward == Approx(550.0 / 150));
  CHECK(h.transfer_ratio == Approx((550.0 - 225) / 225));
  // Default horizon: the shorter curve's last step.
  const Curve short_scratch{{0, 100}, {0, 2}};
  const TransferMetrics d = transfer_metrics(transfer, short_scratch, MetricOptions{.threshold = 6});
  CHECK(d.total_reward == Approx(300.0 / 100));
  CHECK(d.transfer_ratio == Approx((300.0 - 100) / 100));
  // A window start, and a horizon past the curves' end (held constant): transfer over [100, 400]
  // is 600 + 800 + 800 = 2200.
  const TransferMetrics w =
      transfer_metrics(transfer, scratch, MetricOptions{.threshold = 6, .horizon = 400, .start = 100});
  CHECK(w.total_reward == Approx(2200.0 / 300));
}

TEST_CASE("transfer_metrics: negative returns measured from the random policy's floor", "[transfer_metrics]") {
  // Returns -8, -6, -4, -4 (transfer) and -10, -8, -6, -4 (scratch); random policy -10.
  // Areas above the floor over [0, 300]: transfer (2+4)/2*100 + (4+6)/2*100 + 6*100 = 1400;
  // scratch (0+2)/2*100 + (2+4)/2*100 + (4+6)/2*100 = 900. Ratio 500 / 900.
  const Curve t{{0, 100, 200, 300}, {-8, -6, -4, -4}};
  const Curve s{{0, 100, 200, 300}, {-10, -8, -6, -4}};
  const TransferMetrics m = transfer_metrics(t, s, MetricOptions{.threshold = -5, .floor = -10});
  CHECK(m.transfer_ratio == Approx(500.0 / 900));
  CHECK(m.jumpstart == Approx(2));
  CHECK(m.total_reward == Approx(-1600.0 / 300));
  CHECK(m.time_to_threshold == Approx(150));  // -5 between (100, -6) and (200, -4)
  // Worse than scratch: negative ratio. Scratch at the floor: NaN.
  const TransferMetrics worse = transfer_metrics(s, t, MetricOptions{.threshold = -5, .floor = -10});
  CHECK(worse.transfer_ratio == Approx(-500.0 / 1400));
  const Curve at_floor{{0, 300}, {-10, -10}};
  CHECK(std::isnan(transfer_metrics(t, at_floor, MetricOptions{.threshold = -5, .floor = -10}).transfer_ratio));
}

TEST_CASE("transfer_metrics: curves starting late, repeated steps", "[transfer_metrics]") {
  // Held at 1 over [0, 50], linear to 3 over [50, 150], held at 3 over [150, 200]: 50 + 200 + 150.
  const Curve late{{50, 150}, {1, 3}};
  const Curve jump{{0, 100, 100, 200}, {0, 0, 10, 10}};  // area over [0, 200]: 1000
  const TransferMetrics m = transfer_metrics(late, jump, MetricOptions{.threshold = 2, .horizon = 200});
  CHECK(m.total_reward == Approx(400.0 / 200));
  CHECK(m.transfer_ratio == Approx((400.0 - 1000) / 1000));
  CHECK(m.jumpstart == Approx(1));
  CHECK(m.time_to_threshold == Approx(100));
  CHECK(time_to_threshold(jump, 5) == Approx(100));
}

TEST_CASE("time_to_threshold: interpolation, first crossing, never reached", "[transfer_metrics]") {
  const Curve c{{0, 1, 2, 3}, {0, 5, 3, 7}};
  CHECK(time_to_threshold(c, 4) == Approx(0.8));
  CHECK(time_to_threshold(c, 5) == Approx(1));
  CHECK(time_to_threshold(c, 6) == Approx(2.75));  // the dip to 3 does not count as reaching 6
  CHECK(time_to_threshold(c, -1) == 0);              // starts above
  CHECK(std::isnan(time_to_threshold(c, 7.5)));
  const TransferMetrics never =
      transfer_metrics(transfer, scratch, MetricOptions{.threshold = 9, .alignment_steps = 500});
  CHECK(std::isnan(never.time_to_threshold));
  CHECK(std::isnan(never.time_to_threshold_with_alignment));
  CHECK_THAT(invalid_argument_of([&] { (void)time_to_threshold(c, std::nan("")); }), Contains("threshold"));
}

TEST_CASE("transfer_metrics: refusals name the option", "[transfer_metrics]") {
  CHECK_THAT(invalid_argument_of([] { (void)transfer_metrics(transfer, scratch, MetricOptions{}); }),
             Contains("threshold"));
  CHECK_THAT(invalid_argument_of([] {
               (void)transfer_metrics(transfer, scratch, MetricOptions{.threshold = 1, .tail_points = 0});
             }),
             Contains("tail_points = 0"));
  CHECK_THAT(invalid_argument_of([] {
               (void)transfer_metrics(transfer, scratch, MetricOptions{.threshold = 1, .tail_points = 5});
             }),
             Contains("tail_points = 5"));
  CHECK_THAT(invalid_argument_of([] {
               (void)transfer_metrics(transfer, scratch, MetricOptions{.threshold = 1, .alignment_steps = -1});
             }),
             Contains("alignment_steps = -1"));
  CHECK_THAT(invalid_argument_of([] {
               (void)transfer_metrics(transfer, scratch, MetricOptions{.threshold = 1, .horizon = 0});
             }),
             Contains("horizon = 0"));
  CHECK_THAT(invalid_argument_of([] { (void)transfer_metrics(Curve{{0}, {}}, scratch, MetricOptions{.threshold = 1}); }),
             Contains("transfer: curve has 1 steps but 0 values"));
  CHECK_THAT(invalid_argument_of([] { (void)transfer_metrics(transfer, Curve{}, MetricOptions{.threshold = 1}); }),
             Contains("scratch: curve is empty"));
}

TEST_CASE("normalized_score: random is 0, scratch is 1", "[transfer_metrics]") {
  CHECK(normalized_score(5, 1, 9) == Approx(0.5));
  CHECK(normalized_score(1, 1, 9) == 0);
  CHECK(normalized_score(9, 1, 9) == 1);
  CHECK(normalized_score(-50, -100, -20) == Approx(50.0 / 80));
  CHECK_THAT(invalid_argument_of([] { (void)normalized_score(1, 2, 2); }), Contains("r_scratch = 2 equals r_random = 2"));
}
