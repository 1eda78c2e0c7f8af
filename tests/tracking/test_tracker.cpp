// The tracker: two CV targets under 10 false alarms a scan and Pd 0.9, each
// track a cv-kalman from the registry, by every association: both held by
// confirmed tracks, no clutter confirmed, GOSPA below the sensor's noise;
// and bad options refused.
#include "chaostrack/metrics/gospa.hpp"
#include "chaostrack/predictor/factory.hpp"
#include "chaostrack/predictor/tracking/tracker.hpp"
#include "chaostrack/sim/clutter.hpp"

#include <Eigen/LU>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace chaostrack;
using namespace chaostrack::predictor::tracking;

namespace {
struct Outcome {
  double mean_gospa = 0, mean_missed = 0, mean_false = 0;
  long started = 0, confirmed = 0;
  std::size_t confirmed_at_end = 0;
};

Outcome run(const std::string &association, double clutter_rate, std::uint64_t seed) {
  predictor::Parameters p;
  p.set("process_noise", 0.5);
  p.set("measurement_noise", 5.0);
  const predictor::PredictorSpec spec{"cv-kalman", "", p};
  predictor::RunInfo info;
  info.interval = 1;
  info.axes = {"x", "y", "z"};
  info.measurement_covariance = Eigen::MatrixXd::Identity(3, 3) * 25;
  TrackerOptions o;
  o.association = association;
  o.detection_probability = 0.9;
  o.clutter_density = clutter_rate / (3000.0 * 2000 * 1000); // the clutter box's volume
  Tracker tracker([&](std::uint64_t) { return predictor::make_predictor(spec, 3); }, info, o, seed);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 5);
  std::bernoulli_distribution detected(0.9);
  sim::ClutterModel clutter;
  clutter.rate = clutter_rate;
  clutter.seed = seed;
  Outcome out;
  int scored = 0;
  for (int k = 0; k < 60; ++k) {
    const double t = k;
    Eigen::MatrixXd truths(2, 3);
    truths.row(0) << 30 * t, 0, 1000;
    truths.row(1) << 0, 1000 - 20 * t, 1000;
    std::vector<Eigen::VectorXd> scan;
    for (int i = 0; i < 2; ++i)
      if (detected(rng))
        scan.push_back(truths.row(i).transpose() +
                       Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    for (const auto &c :
         sim::box_clutter(clutter, Eigen::Vector3d(-500, -500, 500),
                          Eigen::Vector3d(2500, 1500, 1500), static_cast<std::uint64_t>(k)))
      scan.push_back(c);
    tracker.scan(t, scan, t + 1);
    if (k >= 10) { // past initiation
      const auto g = metrics::gospa(truths, tracker.confirmed_estimates(), {50, 2, 2});
      out.mean_gospa += g.distance;
      out.mean_missed += static_cast<double>(g.missed_count);
      out.mean_false += static_cast<double>(g.false_count);
      ++scored;
    }
  }
  out.mean_gospa /= scored;
  out.mean_missed /= scored;
  out.mean_false /= scored;
  out.started = tracker.tracks_started();
  out.confirmed = tracker.tracks_confirmed();
  out.confirmed_at_end = static_cast<std::size_t>(tracker.confirmed_estimates().rows());
  return out;
}
} // namespace

TEST(Tracker, TwoTargetsInClutterAreHeldByConfirmedTracks) {
  for (const std::string association : {"gnn", "nearest", "pda", "jpda"}) {
    const Outcome o = run(association, 10, 3);
    std::printf("%s: mean GOSPA %.3g m (missed %.3g, false %.3g a scan), %ld tracks started, "
                "%ld confirmed\n",
                association.c_str(), o.mean_gospa, o.mean_missed, o.mean_false, o.started,
                o.confirmed);
    EXPECT_EQ(o.confirmed_at_end, 2u) << association;
    EXPECT_EQ(o.confirmed, 2) << association; // no clutter confirmed, no track broken
    EXPECT_LT(o.mean_missed, 0.05) << association;
    EXPECT_EQ(o.mean_false, 0) << association;
    // Below the noise of a detection (5 m per axis, 8.7 m in 3-D): the
    // estimates are the filters'.
    EXPECT_LT(o.mean_gospa, 8.7) << association;
  }
}

TEST(Tracker, BadOptionsAndDetectionsAreRefused) {
  predictor::RunInfo info;
  info.measurement_covariance = Eigen::MatrixXd::Identity(3, 3);
  const auto make = [](std::uint64_t) { return predictor::make_predictor({"cv-kalman"}, 3); };
  TrackerOptions bad;
  bad.association = "jpda-ish";
  EXPECT_THROW(Tracker(make, info, bad), std::invalid_argument);
  bad = {};
  bad.gate_probability = 1;
  EXPECT_THROW(Tracker(make, info, bad), std::invalid_argument);
  bad = {};
  bad.confirm_hits = 5;
  EXPECT_THROW(Tracker(make, info, bad), std::invalid_argument);
  bad = {};
  bad.max_speed = -1;
  EXPECT_THROW(Tracker(make, info, bad), std::invalid_argument);
  EXPECT_THROW(Tracker(make, predictor::RunInfo{}, {}), std::invalid_argument); // no R
  Tracker t(make, info, {});
  EXPECT_THROW(t.scan(0, {Eigen::VectorXd::Zero(2)}, 1), std::invalid_argument);
}

TEST(Tracker, ATrackIsConfirmedAtItsThirdHitAndDeletedAtItsThirdMissInARow) {
  predictor::RunInfo info;
  info.measurement_covariance = Eigen::MatrixXd::Identity(3, 3);
  Tracker tracker([](std::uint64_t) { return predictor::make_predictor({"cv-kalman"}, 3); }, info,
                  {});
  const auto at = [](double t) { return Eigen::Vector3d(10 * t, 0, 0); };
  for (int k = 0; k < 3; ++k) {
    tracker.scan(k, {at(k)}, k + 1);
    ASSERT_EQ(tracker.tracks().size(), 1u);
    EXPECT_EQ(tracker.tracks()[0].status, k < 2 ? TrackStatus::tentative : TrackStatus::confirmed)
        << "scan " << k;
  }
  for (int k = 3; k < 6; ++k) {
    tracker.scan(k, {}, k + 1);
    EXPECT_EQ(tracker.tracks().size(), k < 5 ? 1u : 0u) << "scan " << k;
  }
  EXPECT_EQ(tracker.tracks_started(), 1);
  EXPECT_EQ(tracker.tracks_confirmed(), 1);
}

TEST(Tracker, UnderJpdaAGatedDetectionLessLikelyThanAMissStartsATrack) {
  predictor::RunInfo info;
  info.measurement_covariance = Eigen::MatrixXd::Identity(3, 3) * 25;
  TrackerOptions o;
  o.association = "jpda";
  o.detection_probability = 0.9;
  o.clutter_density = 1e-4; // a miss weighs lambda (1 - Pd Pg) = 1.09e-5
  predictor::Parameters p;
  p.set("process_noise", 0.1);
  p.set("measurement_noise", 5.0);
  Tracker tracker(
      [&](std::uint64_t) {
        return predictor::make_predictor({"cv-kalman", "", p}, 3);
      },
      info, o);
  const auto at = [](double t) { return Eigen::Vector3d(10 * t, 0, 1000); };
  for (int k = 0; k < 5; ++k)
    tracker.scan(k, {at(k)}, k + 1);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  ASSERT_EQ(tracker.tracks()[0].status, TrackStatus::confirmed);
  // A second detection at d^2 = 10 (inside the 99 % gate, 11.34): its weight
  // Pd N = 0.9 exp(-5) / ((2 pi)^1.5 |S|^0.5) is below the miss's, so it
  // may be a new target and starts a track; the target's own is taken.
  const Eigen::MatrixXd S = tracker.tracks()[0].covariance + info.measurement_covariance;
  const Eigen::Vector3d other = at(5) + Eigen::Vector3d(std::sqrt(10 * S(0, 0)), 0, 0);
  ASSERT_LT(0.9 * std::exp(-5) / (std::pow(2 * M_PI, 1.5) * std::sqrt(S.determinant())),
            1e-4 * (1 - 0.9 * 0.99));
  tracker.scan(5, {at(5), other}, 6);
  EXPECT_EQ(tracker.tracks_started(), 2);
  EXPECT_TRUE(tracker.tracks()[0].hit);
}
