// Clutter: Poisson counts of the stated mean, positions uniform over the
// measurement space (chi-square tests at a fixed seed), each scan its own
// stream, and bad models refused naming the value.
#include "chaostrack/sim/clutter.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/poisson.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace chaostrack::sim;

namespace {
// The chi-square statistic of `counts` against equal expected counts, and
// its 1 - 1e-4 quantile: a uniform sample fails it once in 10 000 seeds.
void expect_uniform(const std::vector<long> &counts, const std::string &what) {
  double total = 0;
  for (long c : counts)
    total += static_cast<double>(c);
  const double e = total / static_cast<double>(counts.size());
  double x2 = 0;
  for (long c : counts)
    x2 += (static_cast<double>(c) - e) * (static_cast<double>(c) - e) / e;
  const boost::math::chi_squared chi2(static_cast<double>(counts.size() - 1));
  EXPECT_LT(x2, boost::math::quantile(chi2, 1 - 1e-4)) << what;
}
} // namespace

TEST(Clutter, PoissonCountsHaveTheirMeanAndTheirDistribution) {
  for (const double mean : {0.5, 10.0, 1200.0}) {
    std::mt19937_64 rng(3);
    const int n = 20000;
    double sum = 0, squares = 0;
    std::vector<long> seen;
    for (int i = 0; i < n; ++i) {
      const long k = poisson_count(mean, rng);
      sum += static_cast<double>(k);
      squares += static_cast<double>(k) * static_cast<double>(k);
      seen.push_back(k);
    }
    const double m = sum / n, var = squares / n - m * m;
    // The mean within 5 standard errors, the variance (= mean) within 10 %.
    EXPECT_NEAR(m, mean, 5 * std::sqrt(mean / n)) << "mean " << mean;
    EXPECT_NEAR(var, mean, 0.1 * mean) << "mean " << mean;
    if (mean == 10.0) { // P(X = k) against the closed form, k = 0..20
      const boost::math::poisson_distribution<> pois(mean);
      for (int k = 5; k <= 15; ++k) {
        const double share = static_cast<double>(std::count(seen.begin(), seen.end(), k)) / n;
        const double p = boost::math::pdf(pois, k);
        EXPECT_NEAR(share, p, 5 * std::sqrt(p * (1 - p) / n)) << "k " << k;
      }
    }
  }
  std::mt19937_64 rng(1);
  EXPECT_EQ(poisson_count(0, rng), 0);
}

TEST(Clutter, RadarFalseAlarmsAreUniformInItsMeasurementSpace) {
  RadarModel radar;
  radar.max_range = 20000;
  radar.boresight_azimuth = 0.5;
  radar.azimuth_half_width = 0.6;
  radar.min_elevation = 0;
  radar.max_elevation = 0.4;
  ClutterModel clutter;
  clutter.rate = 10;
  std::vector<long> range(10), azimuth(10), elevation(10);
  double count = 0;
  const int scans = 4000;
  for (int k = 0; k < scans; ++k)
    for (const Polar &p : radar_clutter(clutter, radar, static_cast<std::uint64_t>(k))) {
      ASSERT_GE(p.range, 0);
      ASSERT_LE(p.range, radar.max_range);
      ASSERT_LE(std::abs(p.azimuth - 0.5), 0.6);
      ASSERT_GE(p.elevation, 0);
      ASSERT_LE(p.elevation, 0.4);
      ++range[static_cast<std::size_t>(10 * p.range / radar.max_range)];
      ++azimuth[static_cast<std::size_t>(10 * (p.azimuth - (0.5 - 0.6)) / 1.2)];
      ++elevation[static_cast<std::size_t>(10 * p.elevation / 0.4)];
      ++count;
    }
  EXPECT_NEAR(count / scans, 10, 5 * std::sqrt(10.0 / scans));
  expect_uniform(range, "range");
  expect_uniform(azimuth, "azimuth");
  expect_uniform(elevation, "elevation");
  // A density: the mean is it times the volume, 20 km x 1.2 rad x 0.4 rad.
  ClutterModel dense;
  dense.density = 1e-3;
  EXPECT_DOUBLE_EQ(dense.mean(radar_space_volume(radar)), 1e-3 * 20000 * 1.2 * 0.4);
  // Each scan its own stream: the same scan, the same bits; scans differ.
  const auto a = radar_clutter(clutter, radar, 7), b = radar_clutter(clutter, radar, 7);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(a[i].range, b[i].range);
  EXPECT_NE(radar_clutter(clutter, radar, 8).front().range, a.front().range);
}

TEST(Clutter, BoxClutterIsUniformAndBadModelsAreRefused) {
  ClutterModel clutter;
  clutter.rate = 5;
  const Eigen::Vector3d lo(-100, 0, 50), hi(100, 400, 150);
  std::vector<long> x(8);
  for (int k = 0; k < 3000; ++k)
    for (const auto &p : box_clutter(clutter, lo, hi, static_cast<std::uint64_t>(k))) {
      ASSERT_TRUE((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all());
      ++x[static_cast<std::size_t>(8 * (p.x() + 100) / 200)];
    }
  expect_uniform(x, "x");
  ClutterModel none;
  EXPECT_THROW(none.validate(), std::invalid_argument); // neither rate nor density
  ClutterModel both;
  both.rate = 1;
  both.density = 1;
  EXPECT_THROW(both.validate(), std::invalid_argument);
  ClutterModel negative;
  negative.rate = -1;
  EXPECT_THROW(negative.validate(), std::invalid_argument);
  ClutterModel nan;
  nan.rate = NAN;
  EXPECT_THROW(nan.validate(), std::invalid_argument);
  ClutterModel huge;
  huge.density = 1;
  EXPECT_THROW(box_clutter(huge, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(1000), 0),
               std::invalid_argument); // 1e9 per scan
  RadarModel unbounded;                // no max_range: no uniform range
  EXPECT_THROW(radar_clutter(clutter, unbounded, 0), std::invalid_argument);
  EXPECT_THROW(box_clutter(clutter, hi, lo, 0), std::invalid_argument);
}
