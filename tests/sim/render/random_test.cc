// Tests of the renderers' random numbers: ziggurat normals against N(0, 1), independent reproducible streams.
#include "sim/render/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tests/testing/test_support.h"

namespace lightcap::sim {
namespace {

// Moments and tails of 2·10⁶ draws within 5 standard errors, and a Kolmogorov–Smirnov distance below the 0.1 %
// critical value 1.95/√n.
TEST(Rng, NormalMatchesTheStandardNormal) {
  Rng rng(lightcap::testing::TestSeed());
  const int n = 2000000;
  std::vector<double> x(n);
  double s = 0, s2 = 0, s4 = 0;
  int beyond_r = 0;  // the ziggurat's tail region |x| > 3.4426
  for (double& v : x) {
    v = rng.Normal();
    s += v, s2 += v * v, s4 += v * v * v * v;
    beyond_r += std::abs(v) > 3.442619855899;
  }
  const double mean = s / n, var = s2 / n - mean * mean, kurt = s4 / n;
  EXPECT_NEAR(mean, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(kurt, 3.0, 5 * std::sqrt(96.0 / n));
  const double p_tail = std::erfc(3.442619855899 / std::sqrt(2.0));
  EXPECT_NEAR(beyond_r, n * p_tail, 5 * std::sqrt(n * p_tail));
  std::sort(x.begin(), x.end());
  double d = 0;
  for (int i = 0; i < n; i += 97) {
    const double cdf = 0.5 * std::erfc(-x[i] / std::sqrt(2.0));
    d = std::max({d, std::abs(cdf - static_cast<double>(i) / n), std::abs(cdf - static_cast<double>(i + 1) / n)});
  }
  EXPECT_LT(d, 1.95 / std::sqrt(n));
}

TEST(Rng, StreamsAreReproducibleAndDistinct) {
  Rng a = Rng::ForStream(7, 0), b = Rng::ForStream(7, 0), c = Rng::ForStream(7, 1), d = Rng::ForStream(8, 0);
  for (int i = 0; i < 100; ++i) {
    const uint64_t va = a.NextU64();
    EXPECT_EQ(va, b.NextU64());
    EXPECT_NE(va, c.NextU64());
    EXPECT_NE(va, d.NextU64());
  }
  const double u = Rng(1).Uniform();
  EXPECT_GE(u, 0.0);
  EXPECT_LT(u, 1.0);
}

}  // namespace
}  // namespace lightcap::sim
