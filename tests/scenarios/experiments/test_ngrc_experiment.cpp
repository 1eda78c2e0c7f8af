// NG-RC as published (Gauthier et al. 2021): the experiment's protocol on
// two trials, against the scale of the published figure, and its options.
#include "chaostrack/scenarios/experiments/ngrc_experiment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace chaostrack::scenarios;

TEST(NgrcExperiment, TwoTrialsForecastOneLyapunovTimeAtThePublishedScale) {
  NgrcExperiment e = ngrc_trajectories()[0]; // the accurate trajectory
  e.trials = 2;
  const NgrcReport r = run_ngrc_experiment(e);
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_DOUBLE_EQ(r.trials[1].warmup, 15);
  for (const auto &t : r.trials) {
    // The one-step fit is near exact (their train NRMSE is O(1e-4) too) ...
    EXPECT_LT(t.train_nrmse, 1e-3);
    // ... and the normalised predictor's free run stays at the published
    // scale (1.5e-3), far below a forecast that lost the attractor (O(1)).
    EXPECT_LT(t.online_test_nrmse, 1e-2);
    EXPECT_GT(t.online_test_nrmse, 1e-5);
  }
  std::ostringstream out;
  print_ngrc_report(out, r);
  EXPECT_NE(out.str().find("x the published 0.0015"), std::string::npos) << out.str();
}

TEST(NgrcExperiment, BadSettingsAreRefusedNamingTheField) {
  NgrcExperiment e;
  e.trials = 0;
  try {
    run_ngrc_experiment(e);
    FAIL() << "trials 0 accepted";
  } catch (const std::invalid_argument &error) {
    EXPECT_NE(std::string(error.what()).find("trials 0"), std::string::npos) << error.what();
  }
  NgrcExperiment dt;
  dt.dt = -1;
  EXPECT_THROW(run_ngrc_experiment(dt), std::invalid_argument);
}
