// Delay (average mutual information) and dimension (Cao) selection.
#include "chaostrack/predictor/otp_ssct/embedding.hpp"
#include "chaostrack/predictor/otp_ssct/window_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

using namespace chaostrack::predictor;

namespace {

TEST(Embedding, DelayOfASampledSineIsNearAQuarterPeriod) {
  const int period = 40;
  Eigen::VectorXd x(4000);
  for (int i = 0; i < x.size(); ++i)
    x[i] = std::sin(2 * M_PI * i / period + 0.3 * std::sin(0.013 * i)); // not exactly periodic
  const int tau = select_delay(x, 30, 16);
  EXPECT_GE(tau, period / 4 - 3);
  EXPECT_LE(tau, period / 4 + 3);
}

TEST(Embedding, AmiIsLargestAtLagZero) {
  Eigen::VectorXd x(1000);
  for (int i = 0; i < x.size(); ++i)
    x[i] = std::cos(0.1 * i);
  const auto I = average_mutual_information(x, 20);
  for (int lag = 1; lag <= 20; ++lag)
    EXPECT_LE(I[lag], I[0] + 1e-12);
  EXPECT_THROW(average_mutual_information(x.head(10), 20), std::invalid_argument);
}

TEST(Embedding, CaoDimensionOfHenonAndLorenzInKnownRanges) {
  // Henon (a 2-D map): Cao (1997) finds d = 2.
  Eigen::VectorXd h(1500);
  double a = 0.1, b = 0.1;
  for (int i = 0; i < 1600; ++i) {
    const double next = 1 - 1.4 * a * a + b;
    b = 0.3 * a;
    a = next;
    if (i >= 100)
      h[i - 100] = a;
  }
  const int dh = select_dimension(h, 1, 6);
  EXPECT_GE(dh, 2);
  EXPECT_LE(dh, 3);
  // Lorenz x sampled at 0.02 with tau 8: 3 to 5.
  Eigen::VectorXd l(2000);
  double x = 1, y = 0, z = 0;
  for (int i = 0; i < 2000 * 4 + 400; ++i) {
    const double dt = 0.005;
    const double dx = 10 * (y - x), dy = x * (28 - z) - y, dz = x * y - 8.0 / 3 * z;
    x += dt * dx;
    y += dt * dy;
    z += dt * dz;
    if (i >= 400 && (i - 400) % 4 == 0)
      l[(i - 400) / 4] = x;
  }
  const int dl = select_dimension(l, 8, 8);
  EXPECT_GE(dl, 3);
  EXPECT_LE(dl, 5);
  const auto r = cao(l, 8, 6);
  EXPECT_EQ(r.E1.size(), 6u);
  EXPECT_EQ(r.E2.size(), 6u);
}

} // namespace

// On a short history the automatic m is Cao's choice among every dimension
// the history allows (Cao needs 10 points past the largest embedding): the
// cap is found here by trying dimensions until Cao refuses, not by the
// formula choose_embedding uses. White noise never saturates E1 on so few
// points, so the choice is the cap itself, not the fallback m = 2.
TEST(Embedding, AShortHistoryCapsTheDimensionAtTheLargestCaoAllows) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  for (const int n : {30, 40, 57}) {
    Eigen::VectorXd x(n);
    for (auto &v : x)
      v = normal(rng);
    int largest = 0;
    for (int d = 1; d < n; ++d) {
      try {
        select_dimension(x, 1, d);
        largest = d;
      } catch (const std::invalid_argument &) {
        break;
      }
    }
    ASSERT_GT(largest, 2) << n;
    const Embedding e = choose_embedding(x, 1, 0, 16, 64);
    EXPECT_EQ(e.memory, select_dimension(x, 1, largest)) << n;
    EXPECT_NE(e.memory, 2) << n << ": the fallback";
  }
}
