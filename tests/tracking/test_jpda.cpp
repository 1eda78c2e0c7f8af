// JPDA: two PDAs for tracks far apart, the joint events by hand for two
// tracks sharing a detection, belief propagation against the exact
// enumeration, and a dense cluster that stays bounded.
#include "chaostrack/predictor/tracking/jpda.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace chaostrack::predictor::tracking;

namespace {
KalmanTrack track1d(double x, double p, double r) {
  KalmanTrack k;
  k.state = Eigen::VectorXd::Constant(1, x);
  k.covariance = Eigen::MatrixXd::Constant(1, 1, p);
  k.measurement = Eigen::MatrixXd::Identity(1, 1);
  k.noise = Eigen::MatrixXd::Constant(1, 1, r);
  return k;
}
Eigen::VectorXd at(double v) { return Eigen::VectorXd::Constant(1, v); }
double density(double nu, double s) {
  return std::exp(-0.5 * nu * nu / s) / std::sqrt(2 * M_PI * s);
}
} // namespace

TEST(Jpda, TracksFarApartAreTwoPdas) {
  const PdaParameters g{0.9, 0.99, 0.05};
  const std::vector<KalmanTrack> tracks = {track1d(0, 1, 1), track1d(100, 2, 1)};
  const std::vector<Eigen::VectorXd> scan = {at(0.5), at(-1), at(101), at(99.2), at(50)};
  const auto j = jpda_update(tracks, scan, g, 9);
  ASSERT_EQ(j.tracks.size(), 2u);
  EXPECT_EQ(j.clusters, 2u);
  const auto a = pda_update(tracks[0].state, tracks[0].covariance, tracks[0].measurement,
                            tracks[0].noise, {at(0.5), at(-1)}, g);
  const auto b = pda_update(tracks[1].state, tracks[1].covariance, tracks[1].measurement,
                            tracks[1].noise, {at(101), at(99.2)}, g);
  EXPECT_NEAR(j.tracks[0].state[0], a.state[0], 1e-12);
  EXPECT_NEAR(j.tracks[0].covariance(0, 0), a.covariance(0, 0), 1e-12);
  EXPECT_NEAR(j.tracks[1].state[0], b.state[0], 1e-12);
  EXPECT_NEAR(j.tracks[1].covariance(0, 0), b.covariance(0, 0), 1e-12);
  EXPECT_NEAR(j.tracks[1].beta_none, b.beta_none, 1e-12);
}

TEST(Jpda, TwoTracksSharingADetectionByTheirJointEvents) {
  // Tracks at 0 and 2 (S = 2 each), one detection at 0.8. Events: neither
  // (miss^2 lambda), the first (Pd N1 miss), the second (miss Pd N2).
  const PdaParameters g{0.9, 0.99, 0.05};
  const auto j = jpda_update({track1d(0, 1, 1), track1d(2, 1, 1)}, {at(0.8)}, g, 9);
  const double miss = 1 - 0.9 * 0.99, n1 = density(0.8, 2), n2 = density(-1.2, 2);
  const double e0 = miss * miss * 0.05, e1 = 0.9 * n1 * miss, e2 = miss * 0.9 * n2;
  const double total = e0 + e1 + e2;
  EXPECT_EQ(j.clusters, 1u);
  EXPECT_EQ(j.largest_events, 3u);
  EXPECT_NEAR(j.tracks[0].beta[0], e1 / total, 1e-14);
  EXPECT_NEAR(j.tracks[0].beta_none, (e0 + e2) / total, 1e-14);
  EXPECT_NEAR(j.tracks[1].beta[0], e2 / total, 1e-14);
  // The first track's update with its beta: x + K beta nu, K = 1/2.
  EXPECT_NEAR(j.tracks[0].state[0], 0.5 * (e1 / total) * 0.8, 1e-14);
}

TEST(Jpda, BeliefPropagationIsPdaForATrackAloneAndCloseToTheExactOtherwise) {
  const PdaParameters g{0.9, 0.99, 0.05};
  // A track alone, forced past max_events: the approximation is PDA exactly.
  const std::vector<Eigen::VectorXd> scan = {at(0.5), at(-1), at(1.7)};
  const auto cheap = jpda_update({track1d(0, 1, 1)}, scan, g, 9, 1);
  EXPECT_EQ(cheap.approximated, 1u);
  const auto exact = pda_update(at(0), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                Eigen::MatrixXd::Ones(1, 1), scan, g);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(cheap.tracks[0].beta[k], exact.beta[k], 1e-14);
  EXPECT_NEAR(cheap.tracks[0].state[0], exact.state[0], 1e-14);
  // Random clusters of 2-3 tracks and 2-4 detections, all within one
  // another's gates (the hardest case): belief propagation against the
  // exact enumeration, over 500 scans (measured: 0.022 on average, 0.219 at
  // most; loopy propagation is exact on trees only).
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-2, 2);
  double worst = 0, sum = 0;
  int betas = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<KalmanTrack> tracks;
    for (int t = 0; t < 2 + trial % 2; ++t)
      tracks.push_back(track1d(u(rng), 1, 1));
    std::vector<Eigen::VectorXd> dets;
    for (int d = 0; d < 2 + trial % 3; ++d)
      dets.push_back(at(u(rng)));
    const auto e = jpda_update(tracks, dets, g, 9), c = jpda_update(tracks, dets, g, 9, 1);
    for (std::size_t t = 0; t < tracks.size(); ++t)
      for (std::size_t k = 0; k < e.tracks[t].beta.size(); ++k) {
        const double d = std::abs(e.tracks[t].beta[k] - c.tracks[t].beta[k]);
        worst = std::max(worst, d);
        sum += d;
        ++betas;
      }
  }
  std::printf("belief propagation against exact JPDA: beta differs by %.3g at most, %.3g on "
              "average over %d\n",
              worst, sum / betas, betas);
  EXPECT_LT(worst, 0.3);
  EXPECT_LT(sum / betas, 0.03);
  EXPECT_GT(worst, 0.0); // it is an approximation
}

TEST(Jpda, ADenseClusterStaysBoundedAndBadInputIsRefused) {
  // 12 tracks and 12 detections all in one another's gates: 12! x ... joint
  // events, past the bound: approximated, in bounded time.
  std::vector<KalmanTrack> tracks;
  std::vector<Eigen::VectorXd> scan;
  for (int i = 0; i < 12; ++i) {
    tracks.push_back(track1d(0.1 * i, 1, 1));
    scan.push_back(at(0.1 * i + 0.05));
  }
  const auto j = jpda_update(tracks, scan, {0.9, 0.99, 0.05}, 9);
  EXPECT_EQ(j.clusters, 1u);
  EXPECT_EQ(j.approximated, 1u);
  for (const auto &t : j.tracks) {
    EXPECT_TRUE(t.state.allFinite());
    EXPECT_GE(t.beta_none, 0);
  }
  EXPECT_THROW(jpda_update(tracks, scan, {0.9, 0.99, 0.05}, 0), std::invalid_argument);
  EXPECT_THROW(jpda_update(tracks, scan, {0.9, 0.99, 0.05}, 9, 0), std::invalid_argument);
  EXPECT_THROW(jpda_update(tracks, scan, {1.5, 0.99, 0.05}, 9), std::invalid_argument);
}
