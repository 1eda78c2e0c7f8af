// The radar-like sensor and latency: the polar conversion and its
// linearised covariance against finite differences and a Monte Carlo, the
// detection rate against a binomial bound, coverage, the range rate against
// a closed form, and the arrival times.
#include "chaostrack/sim/radar.hpp"
#include "chaostrack/sim/sensor.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

using namespace chaostrack::sim;

namespace {

// A target flying straight from `start` at `velocity`, n samples at dt.
Trajectory straight(const Eigen::Vector3d &start, const Eigen::Vector3d &velocity, int n,
                    double dt) {
  Trajectory t;
  t.state_names = {"x", "y", "z"};
  t.states.resize(n, 3);
  for (int k = 0; k < n; ++k) {
    t.t.push_back(k * dt);
    t.states.row(k) = (start + velocity * (k * dt)).transpose();
  }
  return t;
}

SensorModel radar_sensor(double dt) {
  SensorModel m;
  m.interval = dt;
  RadarModel r;
  r.site = Eigen::Vector3d(100, -200, 10);
  r.range_sigma = 5;
  r.azimuth_sigma = 1e-3;
  r.elevation_sigma = 2e-3;
  m.radar = r;
  return m;
}

} // namespace

TEST(Radar, PolarRoundTripsAndAnglesFollowTheConvention) {
  const Eigen::Vector3d p(3000, 4000, 1200);
  const Polar q = to_polar(p);
  EXPECT_NEAR(q.range, std::sqrt(3000.0 * 3000 + 4000.0 * 4000 + 1200.0 * 1200), 1e-9);
  EXPECT_NEAR(q.azimuth, std::atan2(4000.0, 3000.0), 1e-15); // from x towards y
  EXPECT_NEAR(q.elevation, std::atan2(1200.0, 5000.0), 1e-15);
  EXPECT_LT((to_cartesian(q) - p).norm(), 1e-9);
  // Due y is azimuth +90 degrees; straight up is elevation +90 degrees.
  EXPECT_NEAR(to_polar(Eigen::Vector3d(0, 7, 0)).azimuth, kPi / 2, 1e-15);
  EXPECT_NEAR(to_polar(Eigen::Vector3d(0, 0, 7)).elevation, kPi / 2, 1e-15);
}

TEST(Radar, JacobianMatchesCentralDifferences) {
  const Polar p{8000, 0.7, 0.2};
  const Eigen::Matrix3d J = conversion_jacobian(p);
  const double h[3] = {1e-3, 1e-7, 1e-7};
  for (int c = 0; c < 3; ++c) {
    Polar a = p, b = p;
    (c == 0 ? a.range : c == 1 ? a.azimuth : a.elevation) += h[c];
    (c == 0 ? b.range : c == 1 ? b.azimuth : b.elevation) -= h[c];
    const Eigen::Vector3d fd = (to_cartesian(a) - to_cartesian(b)) / (2 * h[c]);
    EXPECT_LT((J.col(c) - fd).norm(), 1e-6 * std::max(1.0, fd.norm())) << "column " << c;
  }
}

// The linearised covariance against the sample covariance of 10^5 converted
// draws: the whitened sample covariance L^-1 C L^-T must be the identity to
// within its sampling error (each entry's sd is about sqrt(2 / N) = 0.0045 on
// the diagonal, sqrt(1 / N) off it), and the linearisation error at these
// angles (sa^2 ~ 1e-6 relative) is far below that.
TEST(Radar, ConvertedCovarianceMatchesAMonteCarloOf1e5Draws) {
  const Polar truth{6000, -2.1, 0.35};
  const double sr = 8, sa = 1.5e-3, se = 1e-3;
  const Eigen::Matrix3d C = converted_covariance(truth, sr, sa, se);
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> normal(0, 1);
  const int N = 100000;
  const Eigen::Vector3d centre = to_cartesian(truth);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> draws(N);
  for (auto &d : draws) {
    const Polar q{truth.range + sr * normal(rng), truth.azimuth + sa * normal(rng),
                  truth.elevation + se * normal(rng)};
    d = to_cartesian(q) - centre;
    mean += d / N;
  }
  for (const auto &d : draws)
    S += (d - mean) * (d - mean).transpose() / (N - 1);
  const Eigen::Matrix3d L = C.llt().matrixL();
  const Eigen::Matrix3d W =
      L.triangularView<Eigen::Lower>().solve(L.triangularView<Eigen::Lower>().solve(S).transpose());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(W(r, c), r == c ? 1.0 : 0.0, r == c ? 5 * std::sqrt(2.0 / N) : 5 / std::sqrt(N))
          << "whitened entry (" << r << ", " << c << "); linearised\n"
          << C << "\nMonte Carlo\n"
          << S;
  // The Jacobian's columns are orthogonal, of lengths 1, r cos(el) and r:
  // the eigenvalues are sr^2, (r cos(el) sa)^2 and (r se)^2. Not isotropic,
  // and the angular ones grow with the square of the range.
  const auto eigenvalues = [&](double range) {
    Eigen::Vector3d e =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
            converted_covariance({range, truth.azimuth, truth.elevation}, sr, sa, se))
            .eigenvalues();
    std::sort(e.data(), e.data() + 3);
    return e;
  };
  for (double range : {truth.range, 4 * truth.range}) {
    Eigen::Vector3d expected(sr * sr, std::pow(range * std::cos(truth.elevation) * sa, 2),
                             std::pow(range * se, 2));
    std::sort(expected.data(), expected.data() + 3);
    EXPECT_LT((eigenvalues(range) - expected).norm(), 1e-9 * expected.norm()) << range;
  }
}

TEST(Radar, SensedPositionsAreTheConvertedReadingsWithTheirCovariance) {
  const auto truth = straight({5000, 2000, 800}, {-40, 10, 2}, 50, 0.2);
  auto m = radar_sensor(0.2);
  m.radar->covariance = true;
  const auto out = sense(m, truth);
  ASSERT_EQ(out.size(), 50u);
  for (std::size_t k = 0; k < out.size(); ++k) {
    ASSERT_TRUE(out[k].valid && out[k].radar && out[k].covariance);
    const Eigen::Vector3d converted = m.radar->site + to_cartesian(out[k].radar->polar);
    EXPECT_LT((out[k].position - converted).norm(), 1e-9);
    const Eigen::Matrix3d expected = converted_covariance(out[k].radar->polar, 5, 1e-3, 2e-3);
    EXPECT_LT((*out[k].covariance - expected).norm(), 1e-9 * expected.norm());
    EXPECT_DOUBLE_EQ(out[k].arrival, out[k].t); // no latency
  }
  // Same seeds, same bits.
  const auto again = sense(m, truth);
  for (std::size_t k = 0; k < out.size(); ++k)
    EXPECT_EQ(out[k].position, again[k].position);
}

// n = 20000 samples in coverage at Pd = 0.7: the detected fraction within
// 5 binomial sd, sqrt(Pd (1 - Pd) / n) = 0.0032.
TEST(Radar, DetectionRateIsWithinABinomialBound) {
  const auto truth = straight({3000, 0, 500}, {0, 20, 0}, 20000, 0.1);
  auto m = radar_sensor(0.1);
  m.radar->detection_probability = 0.7;
  const auto out = sense(m, truth);
  int detected = 0;
  for (const auto &x : out)
    detected += x.valid;
  const double n = static_cast<double>(out.size()), rate = detected / n;
  EXPECT_NEAR(rate, 0.7, 5 * std::sqrt(0.7 * 0.3 / n)) << detected << " of " << n;
  // A missed detection draws the same noise: the detected samples' readings
  // equal those of Pd = 1.
  m.radar->detection_probability = 1.0;
  const auto all = sense(m, truth);
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (out[k].valid) {
      ASSERT_EQ(out[k].position, all[k].position) << k;
    }
  }
}

TEST(Radar, OutsideTheRangeOrFieldOfViewIsNotDetected) {
  // Level with the site, from 1 km east of it out to 21 km.
  const auto level = straight({1100, -200, 10}, {1000, 0, 0}, 21, 1.0);
  auto m = radar_sensor(1.0);
  m.radar->range_sigma = m.radar->azimuth_sigma = m.radar->elevation_sigma = 0;
  m.radar->max_range = 10000;
  auto out = sense(m, level);
  for (std::size_t k = 0; k < out.size(); ++k)
    EXPECT_EQ(out[k].valid, 1000.0 * (k + 1) <= 10000.0 + 1e-9) << k;
  // Looking north (boresight 90 deg, half width 30 deg): a target due east is unseen.
  m.radar->max_range = std::numeric_limits<double>::infinity();
  m.radar->boresight_azimuth = kPi / 2;
  m.radar->azimuth_half_width = kPi / 6;
  out = sense(m, level);
  for (const auto &x : out)
    EXPECT_FALSE(x.valid);
  // 100 m above the site it is below a 5 degree floor once farther than
  // 100 / tan(5 deg) = 1143 m.
  m.radar->boresight_azimuth = 0;
  m.radar->azimuth_half_width = kPi;
  m.radar->min_elevation = 5 * kPi / 180;
  out = sense(m, straight({1100, -200, 110}, {1000, 0, 0}, 21, 1.0));
  for (std::size_t k = 0; k < out.size(); ++k)
    EXPECT_EQ(out[k].valid, 1000.0 * (k + 1) < 100 / std::tan(5 * kPi / 180)) << k;
}

// Flying radially away at 30 m/s: the range rate is 30 m/s; crossing at the
// closest point it is 0; with noise its sd is the given one.
TEST(Radar, RangeRateIsTheRadialVelocity) {
  const Eigen::Vector3d site(100, -200, 10), dir = Eigen::Vector3d(3, 4, 1).normalized();
  auto m = radar_sensor(0.5);
  m.radar->range_rate_sigma = 0.0;
  const auto out = sense(m, straight(site + 2000 * dir, 30 * dir, 40, 0.5));
  for (const auto &x : out)
    EXPECT_NEAR(*x.radar->range_rate, 30.0, 1e-9);
  m.radar->range_rate_sigma = 0.5;
  const auto noisy = sense(m, straight(site + 2000 * dir, 30 * dir, 4000, 0.5));
  double s2 = 0;
  for (const auto &x : noisy)
    s2 += std::pow(*x.radar->range_rate - 30.0, 2) / noisy.size();
  EXPECT_NEAR(std::sqrt(s2), 0.5, 5 * 0.5 / std::sqrt(2.0 * noisy.size()));
}

// Accelerating radially, r = 2000 + a t^2 / 2: the range rate is a t. The
// truth's velocity is a central difference, exact for a quadratic, at every
// sample but the two ends (one-sided there); a one-sided one everywhere
// would be a dt / 2 behind.
TEST(Radar, RangeRateOfAnAcceleratingTargetIsExactBetweenTheEnds) {
  const Eigen::Vector3d site(100, -200, 10), dir = Eigen::Vector3d(3, 4, 1).normalized();
  const double a = 4, dt = 0.5;
  Trajectory truth;
  truth.state_names = {"x", "y", "z"};
  truth.states.resize(30, 3);
  for (int k = 0; k < 30; ++k) {
    const double t = k * dt;
    truth.t.push_back(t);
    truth.states.row(k) = (site + (2000 + 0.5 * a * t * t) * dir).transpose();
  }
  auto m = radar_sensor(dt);
  m.radar->range_rate_sigma = 0.0;
  const auto out = sense(m, truth);
  ASSERT_EQ(out.size(), 30u);
  for (std::size_t k = 1; k + 1 < out.size(); ++k)
    EXPECT_NEAR(*out[k].radar->range_rate, a * truth.t[k], 1e-9) << k;
}

TEST(Latency, ArrivalIsTheTimeTakenPlusTheDelay) {
  const auto truth = straight({1000, 0, 0}, {10, 0, 0}, 5000, 0.2);
  SensorModel m;
  m.interval = 0.2;
  m.latency = LatencyModel{0.3, 0.0, LatencyModel::Jitter::uniform, 9};
  for (const auto &x : sense(m, truth))
    EXPECT_DOUBLE_EQ(x.arrival, x.t + 0.3);
  // Uniform jitter: delays in [0.3, 0.8], mean 0.55, sd 0.5 / sqrt(12).
  m.latency->jitter = 0.5;
  auto out = sense(m, truth);
  double mean = 0, lo = 1e9, hi = -1e9;
  for (const auto &x : out) {
    const double d = x.arrival - x.t;
    mean += d / out.size();
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_GE(lo, 0.3 - 1e-12);
  EXPECT_LE(hi, 0.8 + 1e-12);
  EXPECT_NEAR(mean, 0.55, 5 * 0.5 / std::sqrt(12.0 * out.size()));
  bool out_of_order = false;
  for (std::size_t k = 1; k < out.size(); ++k)
    out_of_order = out_of_order || out[k].arrival < out[k - 1].arrival;
  EXPECT_TRUE(out_of_order);
  // Exponential jitter: mean delay 0.3 + 0.5, sd 0.5.
  m.latency->distribution = LatencyModel::Jitter::exponential;
  out = sense(m, truth);
  mean = 0;
  for (const auto &x : out)
    mean += (x.arrival - x.t) / out.size();
  EXPECT_NEAR(mean, 0.8, 5 * 0.5 / std::sqrt(static_cast<double>(out.size())));
}

TEST(Radar, BadSettingsNameTheField) {
  const auto truth = straight({1000, 0, 0}, {10, 0, 0}, 10, 0.2);
  const auto fails = [&](SensorModel m, const std::string &what) {
    try {
      sense(m, truth);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument &e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  auto m = radar_sensor(0.2);
  m.radar->detection_probability = 1.5;
  fails(m, "detection probability must be in [0, 1], got 1.5");
  m = radar_sensor(0.2);
  m.radar->range_sigma = -1;
  fails(m, "range sigma must be >= 0, got -1");
  m = radar_sensor(0.2);
  m.radar->min_elevation = 0.5;
  m.radar->max_elevation = 0.1;
  fails(m, "elevation limits");
  m = radar_sensor(0.2);
  m.gaussian = GaussianNoise{Eigen::Vector3d::Constant(1), 1};
  fails(m, "not both");
  m = radar_sensor(0.2);
  m.latency = LatencyModel{-0.1, 0, LatencyModel::Jitter::uniform, 1};
  fails(m, "latency delay and jitter must be >= 0, got -0.1");
}
