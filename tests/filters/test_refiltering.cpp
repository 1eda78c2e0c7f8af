// Late measurements by re-filtering: a filter fed delayed,
// out-of-order measurements equals, to 1e-9 at every step, the same filter fed
// in order (each at its own time) the measurements that have arrived by then.
#include "chaostrack/predictor/filters/imm.hpp"
#include "chaostrack/predictor/filters/kalman.hpp"
#include "chaostrack/predictor/filters/radar_filter.hpp"
#include "chaostrack/predictor/filters/refiltering.hpp"
#include "chaostrack/predictor/filters/singer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

using namespace chaostrack::predictor;

namespace {

constexpr double kDt = 0.2;
constexpr int kSteps = 300;

// Measurement k taken at k dt arrives at k dt + U(0, 1.1) s: up to 6 samples
// late, often overtaking one another; some (`missing`) are never taken.
struct Schedule {
  std::vector<double> arrival;
  std::vector<bool> measured;
  int most_late = 0;
  // Per step k: the samples delivered late just before it, in arrival order.
  std::vector<std::vector<int>> late;
  std::vector<bool> on_time;
};

Schedule make_schedule(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(0.0, 1.1), unit(0.0, 1.0);
  Schedule s;
  for (int k = 0; k < kSteps; ++k) {
    s.arrival.push_back(k * kDt + (k % 7 == 0 ? 0.0 : jitter(rng))); // some on time
    s.measured.push_back(unit(rng) > 0.1);
  }
  s.late.resize(kSteps);
  s.on_time.assign(kSteps, false);
  std::vector<int> order(kSteps);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return s.arrival[a] < s.arrival[b]; });
  for (int j : order) {
    if (!s.measured[j])
      continue;
    const int k = static_cast<int>(std::ceil(s.arrival[j] / kDt - 1e-9));
    if (k == j)
      s.on_time[j] = true;
    else if (k < kSteps) {
      s.late[k].push_back(j);
      s.most_late = std::max(s.most_late, k - j);
    }
  }
  return s;
}

// A weaving target: x = 50 t + 30 sin(0.4 t), measured with unit noise.
std::vector<Eigen::Vector3d> measurements(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Eigen::Vector3d> z;
  for (int k = 0; k < kSteps; ++k) {
    const double t = k * kDt;
    z.emplace_back(50 * t + 30 * std::sin(0.4 * t) + noise(rng),
                   -20 * t + 40 * std::cos(0.3 * t) + noise(rng), 500 + 2 * t + noise(rng));
  }
  return z;
}

// Whether measurement j has reached the filter by step k.
bool arrived(const Schedule &s, int j, int k) {
  return s.measured[j] && s.arrival[j] <= k * kDt + 1e-9;
}

template <class Filter> void expect_late_equals_in_order(const Filter &prototype) {
  const auto s = make_schedule(11);
  const auto z = measurements(12);
  ASSERT_GE(s.most_late, 4); // the schedule is out of order indeed
  RefilteredScalar<Filter> late(prototype);
  late.expect_late(s.most_late);
  int compared = 0;
  for (int k = 0; k + 1 < kSteps; ++k) {
    for (int j : s.late[k])
      ASSERT_TRUE(late.insert(j * kDt, z[j][0])) << "sample " << j << " at step " << k;
    const auto b =
        late.step(k * kDt, s.on_time[k] ? std::optional(z[k][0]) : std::nullopt, (k + 1) * kDt);
    if (k % 5 != 0)
      continue;
    // In order: the measurements that have arrived by step k, each at its own step.
    Filter in_order = prototype;
    std::optional<double> a;
    for (int j = 0; j <= k; ++j)
      a = in_order.step(j * kDt, arrived(s, j, k) ? std::optional(z[j][0]) : std::nullopt,
                        (j + 1) * kDt);
    ASSERT_EQ(a.has_value(), b.has_value()) << "step " << k;
    if (!a)
      continue;
    EXPECT_NEAR(*a, *b, 1e-9) << "step " << k;
    EXPECT_LT((in_order.state() - late.filter().state()).norm(), 1e-9) << "step " << k;
    EXPECT_LT((in_order.covariance() - late.filter().covariance()).norm(), 1e-9) << "step " << k;
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

} // namespace

TEST(Refiltering, ConstantVelocityKalmanFedLateEqualsInOrder) {
  expect_late_equals_in_order(ConstantVelocityKalman(KalmanParameters{2.0, 1.0}));
}

TEST(Refiltering, ConstantAccelerationKalmanFedLateEqualsInOrder) {
  expect_late_equals_in_order(ConstantAccelerationKalman(KalmanParameters{1.0, 1.0}));
}

TEST(Refiltering, SingerAndCurrentStatisticalFedLateEqualInOrder) {
  expect_late_equals_in_order(SingerFilter({}, SingerFilter::Model::singer));
  expect_late_equals_in_order(SingerFilter({}, SingerFilter::Model::current_statistical));
}

TEST(Refiltering, ImmFedLateEqualsInOrder) {
  const auto s = make_schedule(21);
  const auto z = measurements(22);
  RefilteredPredictor<ImmPredictor> late{ImmPredictor()};
  RunInfo info;
  info.interval = kDt;
  info.late_samples = s.most_late;
  late.prepare(info);
  int compared = 0;
  for (int k = 0; k + 1 < kSteps; ++k) {
    for (int j : s.late[k])
      ASSERT_TRUE(late.insert(j * kDt, z[j]));
    const auto *b = late.step(k * kDt, z[k], s.on_time[k], (k + 1) * kDt);
    if (k % 10 != 0)
      continue;
    ImmPredictor in_order;
    const Eigen::VectorXd *a = nullptr;
    for (int j = 0; j <= k; ++j)
      a = in_order.step(j * kDt, z[j], arrived(s, j, k), (j + 1) * kDt);
    ASSERT_EQ(a != nullptr, b != nullptr) << "step " << k;
    if (!a)
      continue;
    EXPECT_LT((*a - *b).norm(), 1e-9) << "step " << k;
    EXPECT_LT((*in_order.covariance() - *late.covariance()).norm(), 1e-9) << "step " << k;
    for (std::size_t m = 0; m < in_order.mode_probabilities().size(); ++m)
      EXPECT_NEAR(in_order.mode_probabilities()[m], late.filter().mode_probabilities()[m], 1e-9);
    ++compared;
  }
  EXPECT_GT(compared, 25);
}

// The late measurement's own variance (a radar's) is kept through the re-run.
TEST(Refiltering, ALateMeasurementKeepsItsOwnVariance) {
  ConstantVelocityKalman in_order;
  RefilteredScalar<ConstantVelocityKalman> late{ConstantVelocityKalman()};
  late.expect_late(3);
  const double z[6] = {0.0, 1.1, 1.9, 3.2, 4.0, 5.1};
  for (int k = 0; k < 6; ++k) {
    const double t = k * 1.0;
    if (k == 3) {
      ASSERT_TRUE(in_order.set_measurement_variance(9.0));
      ASSERT_TRUE(late.set_measurement_variance(25.0)); // for step 3's (missing) nothing
    }
    in_order.step(t, z[k], t + 1);
    late.step(t, k == 3 ? std::nullopt : std::optional(z[k]), t + 1);
    if (k == 4) { // sample 3 arrives now, with variance 9
      ASSERT_TRUE(late.set_measurement_variance(9.0));
      ASSERT_TRUE(late.insert(3.0, z[3]));
    }
  }
  EXPECT_LT((in_order.state() - late.filter().state()).norm(), 1e-12);
  EXPECT_LT((in_order.covariance() - late.filter().covariance()).norm(), 1e-12);
  EXPECT_FALSE(late.set_measurement_variance(-1.0));
  EXPECT_FALSE(late.set_measurement_variance(std::nan("")));
}

TEST(Refiltering, RefusesAMeasuredSampleAndOneOlderThanKept) {
  RefilteredScalar<ConstantVelocityKalman> f{ConstantVelocityKalman()};
  f.expect_late(2);
  for (int k = 0; k < 6; ++k)
    f.step(k, k == 4 ? std::nullopt : std::optional(1.0 * k), k + 1);
  EXPECT_FALSE(f.insert(5.0, 5.0)); // measured already
  EXPECT_FALSE(f.insert(1.0, 1.0)); // older than the 3 steps kept
  EXPECT_FALSE(f.insert(4.5, 1.0)); // no step at that time
  EXPECT_TRUE(f.insert(4.0, 4.0));
  EXPECT_FALSE(f.insert(4.0, 4.0)); // now measured
  // Without expect_late nothing is kept and nothing taken.
  RefilteredScalar<ConstantVelocityKalman> g{ConstantVelocityKalman()};
  g.step(0, std::nullopt, 1);
  EXPECT_FALSE(g.insert(0.0, 1.0));
}

TEST(Refiltering, DeclinesWhatItsFilterWouldDeclineWithoutTellingIt) {
  // The IMM takes a positive definite 3 x 3 covariance only; a radar filter
  // on converted points takes no raw reading, a polar one no noise-free one.
  RefilteredPredictor<ImmPredictor> imm{ImmPredictor()};
  EXPECT_TRUE(imm.set_measurement_covariance(Eigen::Matrix3d::Identity()));
  EXPECT_FALSE(imm.set_measurement_covariance(Eigen::Matrix3d(-Eigen::Matrix3d::Identity())));
  EXPECT_FALSE(imm.set_measurement_covariance(Eigen::Matrix2d::Identity()));
  RawReading r;
  r.range = 1000;
  r.range_sigma = 5;
  r.azimuth_sigma = r.elevation_sigma = 0.01;
  RadarFilterParameters converted;
  converted.measurement = RadarMeasurement::converted;
  RefilteredPredictor<RadarFilter> to_points{RadarFilter(converted)}, polar{RadarFilter()};
  EXPECT_FALSE(to_points.set_raw_reading(r));
  EXPECT_TRUE(polar.set_raw_reading(r));
  r.azimuth_sigma = 0;
  EXPECT_FALSE(polar.set_raw_reading(r));
  EXPECT_FALSE(polar.set_measurement_covariance(Eigen::Matrix2d::Identity()));
}
