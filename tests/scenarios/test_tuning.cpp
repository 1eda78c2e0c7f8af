// chaostrack tune against closed forms: on a truth drawn from the CV
// filter's own model (q = 0.5, sensor sigma 2) the filter is optimal at its
// true noises. Its one-step mean depends only on their ratio (the
// maneuvering index), so RMSE finds the ratio; the log score, which also
// sees the covariance, finds both. And bad settings named.
#include "chaostrack/scenarios/tuning.hpp"

#include "chaostrack/scenarios/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace chaostrack::scenarios;

namespace {

Scenario cv_truth() {
  return parse_scenario(R"(name: cv-truth
source: {type: kinematic, model: cv, process_noise: 0.5}
sampling: {interval: 0.5, samples: 400}
sensor: {gaussian: {sigma: 2.0}}
predictors: [{type: cv-kalman}]
metrics: {warmup: 20}
)",
                        "cv-truth.yaml");
}

TuneSettings cv_settings(const std::string &objective) {
  TuneSettings t;
  t.predictor = {"cv-kalman"};
  t.predictor.parameters.set("process_noise", 2.0); // 4x the truth
  t.predictor.parameters.set("measurement_noise", 0.7);
  t.params = {"process_noise", "measurement_noise"};
  t.objective = objective;
  t.train_seeds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  t.test_seeds = {11, 12, 13, 14, 15, 16};
  t.budget = 80;
  return t;
}

double tuned(const TuneReport &r, const std::string &key) {
  for (const auto &p : r.parameters)
    if (p.key == key)
      return p.tuned;
  return NAN;
}

} // namespace

TEST(Tune, RmseRecoversTheRatioOfTheNoisesOnTheFiltersOwnModel) {
  const auto r = tune(cv_truth(), cv_settings("rmse_3d@1"));
  const double ratio = tuned(r, "process_noise") / tuned(r, "measurement_noise");
  EXPECT_NEAR(ratio / (0.5 / 2.0), 1.0, 0.2)
      << "q " << tuned(r, "process_noise") << ", r " << tuned(r, "measurement_noise");
  EXPECT_LE(r.evaluations.size(), 80u);
  EXPECT_LE(r.evaluations[r.best].objective, r.evaluations.front().objective);
  EXPECT_EQ(r.test_rmse_tuned.size(), 6u);
}

TEST(Tune, TheLogScoreRecoversBothNoises) {
  const auto r = tune(cv_truth(), cv_settings("log_score@1"));
  EXPECT_NEAR(tuned(r, "process_noise") / 0.5, 1.0, 0.1) << r.stop_reason;
  EXPECT_NEAR(tuned(r, "measurement_noise") / 2.0, 1.0, 0.1) << r.stop_reason;
}

TEST(Tune, BadSettingsAreNamed) {
  const auto message = [](TuneSettings t) {
    try {
      tune(cv_truth(), t);
    } catch (const std::invalid_argument &e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  auto t = cv_settings("rmse_3d@1");
  t.params = {"process_noice"};
  EXPECT_NE(message(t).find("cv-kalman has no parameter 'process_noice'"), std::string::npos)
      << message(t);
  t = cv_settings("rmse_3d@1");
  t.test_seeds = {10, 11};
  EXPECT_EQ(message(t), "seed 10 is both a training and a test seed: they must be disjoint");
  t = cv_settings("rmse_3d@1");
  t.bounds["process_noise"] = {2, 1};
  EXPECT_EQ(message(t), "--bounds process_noise=2:1: an empty or inverted range");
  t = cv_settings("rmse_3d@1.3s");
  EXPECT_NE(message(t).find("must be a whole number of samples"), std::string::npos)
      << message(t);
  t = cv_settings("rmse_3d@1");
  t.predictor = {"otp-ssct"};
  t.params = {"normalise"};
  EXPECT_NE(message(t).find("not a number"), std::string::npos) << message(t);
  t = cv_settings("nees@1");
  EXPECT_NE(message(t).find("unknown metric 'nees'"), std::string::npos) << message(t);
}
