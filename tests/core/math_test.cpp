#include <armxfer/core/math.hpp>
#include <armxfer/core/random.hpp>

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

using namespace armxfer;

TEST_CASE("sincos is within a few ulp of std::sin and std::cos", "[core]") {
  double worst_f = 0, worst_d = 0;
  for (int i = -300000; i <= 300000; ++i) {
    const double x = i * 1e-4;  // [-30, 30]
    float sf, cf;
    sincos(static_cast<float>(x), sf, cf);
    const double xf = static_cast<float>(x);
    worst_f = std::max({worst_f, std::abs(sf - std::sin(xf)), std::abs(cf - std::cos(xf))});
    double sd, cd;
    sincos(x, sd, cd);
    worst_d = std::max({worst_d, std::abs(sd - std::sin(x)), std::abs(cd - std::cos(x))});
  }
  CHECK(worst_f < 2.5e-7);
  CHECK(worst_d < 5e-16);
}

TEST_CASE("a vectorized sincos loop equals the scalar call bit for bit", "[core]") {
  std::vector<float> x(1031), s(x.size()), c(x.size());
  Rng rng(1);
  for (auto& v : x) v = rng.uniform(-20.0f, 20.0f);
  for (std::size_t i = 0; i < x.size(); ++i) sincos(x[i], s[i], c[i]);
  for (std::size_t i = 0; i < x.size(); i += 97) {
    volatile float xi = x[i];
    float s1, c1;
    sincos(static_cast<float>(xi), s1, c1);
    CHECK(s1 == s[i]);
    CHECK(c1 == c[i]);
  }
}

TEST_CASE("clamp", "[core]") {
  CHECK(clamp(2.0, -1.0, 1.0) == 1.0);
  CHECK(clamp(-2.0, -1.0, 1.0) == -1.0);
  CHECK(clamp(0.25, -1.0, 1.0) == 0.25);
}

TEST_CASE("Rng streams are deterministic and distinct", "[core]") {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 10; ++i) {
    const auto x = a();
    CHECK(x == b());
  }
  CHECK(a() != c());
  CHECK(derive_seed(1, 0) != derive_seed(1, 1));
  CHECK(derive_seed(1, 0) != derive_seed(2, 0));
  double mean = 0, var = 0;
  Rng r(5);
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    mean += z;
    var += z * z;
  }
  mean /= n;
  var = var / n - mean * mean;
  CHECK(std::abs(mean) < 0.01);
  CHECK(std::abs(var - 1) < 0.02);
  Rng u(9);
  for (int i = 0; i < 1000; ++i) {
    const float f = u.uniform<float>();
    CHECK((f >= 0.0f && f < 1.0f));
    CHECK(u.below(7) < 7u);
  }
}
