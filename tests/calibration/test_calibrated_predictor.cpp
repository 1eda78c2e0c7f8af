// The calibrated region of any predictor (CalibratedPredictor) and the levels
// under it (ConformalLevels): Prop. 4.1's bound for one gamma, with the
// feedback delayed as a horizon delays it; one BOA update by hand; on i.i.d.
// Gaussian errors the region is the errors' own 95 % ellipsoid; a
// predictor's own covariance kept unless asked; late measurements resolve.
#include "chaostrack/predictor/calibration/calibrated_predictor.hpp"

#include "chaostrack/predictor/parameters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <random>
#include <stdexcept>

using namespace chaostrack::predictor;

namespace {

// Predicts `value` everywhere ahead; states `variance` I if > 0.
class Constant final : public Predictor {
public:
  Constant(int d, double value, double variance)
      : prediction_(Eigen::VectorXd::Constant(d, value)),
        covariance_(Eigen::MatrixXd::Identity(d, d) * variance) {}
  int dimension() const override { return static_cast<int>(prediction_.size()); }
  const Eigen::VectorXd *step(double, const Eigen::Ref<const Eigen::VectorXd> &, bool,
                              double) override {
    return &prediction_;
  }
  const Eigen::MatrixXd *covariance() const override {
    return covariance_(0, 0) > 0 ? &covariance_ : nullptr;
  }
  bool forecast(const std::vector<double> &times, Forecast &out) override {
    out.mean = prediction_.replicate(1, static_cast<Eigen::Index>(times.size()));
    out.covariance.assign(covariance_(0, 0) > 0 ? times.size() : 0, covariance_);
    return true;
  }
  bool insert(double, const Eigen::Ref<const Eigen::VectorXd> &) override { return true; }

private:
  Eigen::VectorXd prediction_;
  Eigen::MatrixXd covariance_;
};

RunInfo run_info(std::vector<int> horizons, int late = 0) {
  RunInfo info;
  info.interval = 1;
  info.horizons = std::move(horizons);
  info.late_samples = late;
  return info;
}

// Whether z (d) lies in the 95 % region of covariance C about 0.
bool inside(const Eigen::VectorXd &z, const Eigen::MatrixXd &C) {
  return z.dot(C.ldlt().solve(z)) <= 7.814727903251178; // chi2_3(0.95)
}

} // namespace

TEST(ConformalLevels, OneGammaObeysProposition41AlsoWithTheFeedbackDelayed) {
  // Regions issued now, outcomes D steps later (a horizon of D samples): the
  // level then moves at most D steps on stale radii, so the bound's slack
  // grows to max(alpha, 1 - alpha) + gamma D (the telescoping sum of Eq. 2).
  std::mt19937_64 rng(5);
  std::exponential_distribution<double> exp1(1.0);
  for (const int D : {0, 25})
    for (const double gamma : {0.01, 0.1}) {
      ConformalLevels levels(0.95, {gamma});
      std::vector<double> window;
      std::deque<std::pair<std::vector<double>, double>> issued;
      long misses = 0;
      for (int t = 0; t < 4000; ++t) {
        std::vector<double> scores = window, radii;
        const double r = levels.radius(scores, radii);
        issued.emplace_back(radii, r);
        if (static_cast<int>(issued.size()) <= D)
          continue;
        // Scores that shift and burst: no distribution assumed.
        const double s = exp1(rng) * (t < 2000 ? 1.0 : 30.0) * ((t / 100) % 3 ? 1.0 : 1e3);
        misses += levels.update(s, issued.front().first, issued.front().second) ? 1 : 0;
        issued.pop_front();
        window.push_back(s);
        if (window.size() > 200)
          window.erase(window.begin());
        const double T = static_cast<double>(levels.outcomes());
        ASSERT_LE(std::abs(misses / T - 0.05), (0.95 + gamma * (D + 1)) / (gamma * T) + 1e-12)
            << "T = " << T << ", D = " << D << ", gamma = " << gamma;
      }
      EXPECT_EQ(levels.misses(), misses);
    }
}

TEST(ConformalLevels, OneBoaUpdateByHand) {
  // Two experts at radii 1 and 3, uniform weights: aggregate 2. A score of
  // 2.5 misses it: g = 0 - 0.9, regrets r = g (2 - radius) = -0.9, +0.9;
  // eta^-2 = 2.2 * 0.81 = 1.782 each, R = r - r^2 / sqrt(1.782); the weights
  // are proportional to exp(R / sqrt(1.782)): w2 / w1 = exp(1.8 / 1.334916).
  ConformalLevels levels(0.9, {0.01, 0.02});
  EXPECT_TRUE(levels.update(2.5, {1.0, 3.0}, 2.0));
  const double ratio = std::exp(1.8 / std::sqrt(1.782));
  EXPECT_NEAR(levels.weights()[0], 1 / (1 + ratio), 1e-12);
  EXPECT_NEAR(levels.weights()[1], ratio / (1 + ratio), 1e-12);
  EXPECT_NEAR(levels.weights()[1], 0.793868, 1e-6); // exp(1.348399) = 3.85125 by hand
  // Each expert's own level: expert 1 missed (2.5 > 1), expert 2 did not.
  EXPECT_DOUBLE_EQ(levels.levels()[0], 0.1 + 0.01 * (0.1 - 1));
  EXPECT_DOUBLE_EQ(levels.levels()[1], 0.1 + 0.02 * 0.1);
}

TEST(ConformalLevels, TheRadiusIsTheFiniteSampleQuantile) {
  ConformalLevels levels(0.7, {1e-9});
  std::vector<double> scores = {5, 1, 4, 2, 3, 6, 7}, radii;
  // n = 7: ceil(0.7 * 8 = 5.6), the 6th smallest; as AdaptiveConformal's.
  EXPECT_EQ(levels.radius(scores, radii), 6.0);
  std::vector<double> none;
  EXPECT_EQ(levels.radius(none, radii), std::numeric_limits<double>::infinity());
  EXPECT_THROW(ConformalLevels(0.9, {}), std::invalid_argument);
  EXPECT_THROW(ConformalLevels(0.9, {-1.0}), std::invalid_argument);
}

TEST(CalibratedPredictor, OnIidGaussianErrorsTheRegionIsTheirOwn95PercentEllipsoid) {
  // Measurements N(0, Sigma) about a predictor stuck at 0: the errors are the
  // measurements. The calibrated covariance tends to Sigma, and 95 % of the
  // measurements fall in the region at every horizon.
  Eigen::Matrix3d A;
  A << 2, 0, 0, 0.5, 1, 0, -0.3, 0.2, 0.5;
  const Eigen::Matrix3d Sigma = A * A.transpose();
  for (const std::string method : {"quantile-tracking", "aci", "agaci"}) {
    CalibrationSpec spec;
    spec.method = method;
    CalibratedPredictor p(std::make_unique<Constant>(3, 0.0, 0.0), spec);
    p.prepare(run_info({1, 5}));
    std::mt19937_64 rng(9);
    std::normal_distribution<double> n01;
    const int T = 6000;
    std::vector<Eigen::Vector3d> z(T + 6);
    for (auto &v : z)
      v = A * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    std::deque<std::pair<int, Eigen::MatrixXd>> regions5;
    long covered1 = 0, scored1 = 0, covered5 = 0, scored5 = 0;
    Eigen::MatrixXd last;
    Forecast f;
    for (int k = 0; k < T; ++k) {
      if (last.size() > 0 && inside(z[k], last))
        ++covered1;
      scored1 += last.size() > 0;
      while (!regions5.empty() && regions5.front().first == k) {
        covered5 += inside(z[k], regions5.front().second);
        ++scored5;
        regions5.pop_front();
      }
      ASSERT_NE(p.step(k, z[k], true, k + 1), nullptr);
      last = p.covariance() ? *p.covariance() : Eigen::MatrixXd();
      ASSERT_TRUE(p.forecast({k + 5.0}, f));
      if (f.covariance[0].allFinite())
        regions5.emplace_back(k + 5, f.covariance[0]);
    }
    EXPECT_TRUE(p.issued(0) == RegionSource::calibrated && p.issued(1) == RegionSource::calibrated);
    EXPECT_GT(scored1, T - 100) << method;
    EXPECT_NEAR(static_cast<double>(covered1) / scored1, 0.95, 0.01) << method;
    EXPECT_NEAR(static_cast<double>(covered5) / scored5, 0.95, 0.01) << method;
    // S r / chi2 with S -> Sigma and r -> chi2_3(0.95): Sigma within 25 %.
    EXPECT_LT((last - Sigma).norm() / Sigma.norm(), 0.25) << method << "\n" << last;
  }
}

TEST(CalibratedPredictor, KeepsAPredictorsOwnCovarianceUnlessAskedAndStatesNoneTooEarly) {
  CalibratedPredictor own(std::make_unique<Constant>(2, 0.0, 4.0), CalibrationSpec{});
  CalibrationSpec always;
  always.mode = CalibrationSpec::Mode::always;
  CalibratedPredictor replaced(std::make_unique<Constant>(2, 0.0, 4.0), always);
  own.prepare(run_info({1}));
  replaced.prepare(run_info({1}));
  const Eigen::Vector2d z(0.5, -0.5);
  for (int k = 0; k < 40; ++k) {
    own.step(k, z * (k % 3 - 1.0), true, k + 1);
    replaced.step(k, z * (k % 3 - 1.0), true, k + 1);
    ASSERT_NE(own.covariance(), nullptr);
    EXPECT_EQ((*own.covariance())(0, 0), 4.0); // its own, untouched
    // Calibrated: none until 19 errors (ceil(0.95 / 0.05)) are known.
    EXPECT_EQ(replaced.covariance() != nullptr, k >= 19) << k;
  }
  EXPECT_EQ(own.issued(0), RegionSource::own);
  EXPECT_EQ(replaced.issued(0), RegionSource::calibrated);
}

TEST(CalibratedPredictor, ALateMeasurementResolvesThePredictionOfItsTime) {
  // Every measurement arrives 2 samples late, through insert(): the regions
  // appear as they would on time (after 19 errors), not never.
  CalibrationSpec always;
  always.mode = CalibrationSpec::Mode::always;
  CalibratedPredictor p(std::make_unique<Constant>(1, 0.0, 0.0), always);
  p.prepare(run_info({1}, 2));
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n01;
  std::vector<double> z(100);
  for (auto &v : z)
    v = n01(rng);
  int first = -1;
  for (int k = 0; k < 100; ++k) {
    if (k >= 2)
      p.insert(k - 2, Eigen::VectorXd::Constant(1, z[k - 2]));
    p.step(k, Eigen::VectorXd::Zero(1), false, k + 1);
    if (first < 0 && p.covariance())
      first = k;
  }
  EXPECT_EQ(first, 21); // 19 errors known after the insert of sample 19 (at step 21)
}

TEST(CalibrationSpec, BadSettingsNameTheKeyAndValue) {
  // ParameterError::key() is the key; the message the value.
  const auto key_and_message = [](const CalibrationSpec &s) {
    try {
      s.validate();
    } catch (const ParameterError &e) {
      return e.key() + ": " + e.what();
    }
    return std::string("(no error)");
  };
  std::vector<std::pair<CalibrationSpec, std::string>> cases(4);
  cases[0].first.coverage = 1;
  cases[0].second = "calibrate.coverage: must be in (0, 1), got 1";
  cases[1].first.window = 5;
  cases[1].second = "calibrate.window: must be >= 10 errors, got 5";
  cases[2].first.method = "bayes";
  cases[2].second = "calibrate.method: must be quantile-tracking, aci or agaci, got 'bayes'";
  cases[3].first.gamma = 0;
  cases[3].second = "calibrate.gamma: must be in (0, 1), got 0";
  for (const auto &[spec, expected] : cases)
    EXPECT_EQ(key_and_message(spec), expected);
  EXPECT_EQ(key_and_message(CalibrationSpec{}), "(no error)");
}

// Predicts 0; states `variance` I for its first `stated` predictions only.
class StatesEarly final : public Predictor {
public:
  StatesEarly(int d, double variance, int stated)
      : prediction_(Eigen::VectorXd::Zero(d)),
        covariance_(Eigen::MatrixXd::Identity(d, d) * variance), stated_(stated) {}
  int dimension() const override { return static_cast<int>(prediction_.size()); }
  const Eigen::VectorXd *step(double, const Eigen::Ref<const Eigen::VectorXd> &, bool,
                              double) override {
    ++steps_;
    return &prediction_;
  }
  const Eigen::MatrixXd *covariance() const override {
    return steps_ <= stated_ ? &covariance_ : nullptr;
  }

private:
  Eigen::VectorXd prediction_;
  Eigen::MatrixXd covariance_;
  int stated_, steps_ = 0;
};

// Decided per prediction: a predictor that states a covariance only in its
// first 10 predictions (the mixture before a member without one wakes) has
// its own there, then the calibrated region from the 20th error on, learnt
// from every error since the first; never no region for the rest of the run.
TEST(CalibratedPredictor, ARegionIsDecidedPerPrediction) {
  CalibratedPredictor p(std::make_unique<StatesEarly>(3, 1.0, 10), CalibrationSpec{});
  p.prepare(run_info({1}));
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n01;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d z(n01(rng), n01(rng), n01(rng));
    ASSERT_NE(p.step(k, z, true, k + 1), nullptr);
    const RegionSource expected = k < 10   ? RegionSource::own
                                  : k < 19 ? RegionSource::none
                                           : RegionSource::calibrated;
    EXPECT_EQ(p.issued(0), expected) << k;
    EXPECT_EQ(p.covariance() != nullptr, expected != RegionSource::none) << k;
  }
}

// An own covariance that proves overconfident is replaced: 0.01 I where the
// errors are N(0, I) (R known, 0) misses most outcomes and is corrected soon
// after 19 of them; I itself, consistent, is kept over 3000 outcomes.
TEST(CalibratedPredictor, AnOverconfidentOwnCovarianceIsCorrectedAConsistentOneKept) {
  for (const double variance : {0.01, 1.0}) {
    CalibratedPredictor p(std::make_unique<Constant>(3, 0.0, variance), CalibrationSpec{});
    RunInfo info = run_info({1, 5});
    info.measurement_covariance = Eigen::Matrix3d::Zero();
    p.prepare(info);
    std::mt19937_64 rng(8);
    std::normal_distribution<double> n01;
    int first_corrected = -1, corrected = 0, covered = 0, scored = 0;
    Eigen::MatrixXd last;
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector3d z(n01(rng), n01(rng), n01(rng));
      if (last.size() > 0 && k > 500) {
        covered += inside(z, last);
        ++scored;
      }
      ASSERT_NE(p.step(k, z, true, k + 1), nullptr);
      last = *p.covariance();
      if (p.issued(0) == RegionSource::corrected) {
        ++corrected;
        if (first_corrected < 0)
          first_corrected = k;
      }
    }
    if (variance < 1) {
      EXPECT_GE(first_corrected, 19);
      EXPECT_LE(first_corrected, 40);
      EXPECT_NEAR(static_cast<double>(covered) / scored, 0.95, 0.015); // the calibrated region's
    } else {
      EXPECT_EQ(corrected, 0);
      EXPECT_EQ(p.issued(0), RegionSource::own);
    }
  }
}

// Quantile tracking by hand: started at split conformal's quantile of the
// first scores, then q += gamma max(scores) (err - alpha); never +inf.
TEST(ConformalLevels, QuantileTrackingMovesTheRadiusByHand) {
  ConformalLevels levels(0.8, {0.1}, ConformalLevels::Rule::quantile_tracking);
  std::vector<double> scores = {1, 2, 3, 4}, radii;
  // n = 4: ceil(0.8 * 5) = 4, the 4th smallest.
  EXPECT_EQ(levels.radius(scores, radii), 4.0);
  EXPECT_DOUBLE_EQ(radii[0], 0.4);             // eta = 0.1 * 4
  EXPECT_TRUE(levels.update(5.0, radii, 4.0)); // a miss: + 0.4 (1 - 0.2)
  scores = {1, 2, 3, 4, 5};
  EXPECT_DOUBLE_EQ(levels.radius(scores, radii), 4.32);
  EXPECT_DOUBLE_EQ(radii[0], 0.5);
  EXPECT_FALSE(levels.update(1.0, radii, 4.32)); // a hit: - 0.5 * 0.2
  EXPECT_DOUBLE_EQ(levels.radius(scores, radii), 4.22);
  EXPECT_THROW(ConformalLevels(0.9, {0.1, 0.2}, ConformalLevels::Rule::quantile_tracking),
               std::invalid_argument);
}
