#pragma once
// The run's score phase, for runner.cpp.
#include "chaostrack/scenarios/run/runner.hpp"

#include <string>

namespace chaostrack::scenarios {

// Sets each horizon's first_scored (HorizonRun, kScoringRule).
void set_first_scored(PredictorRun &run, const Series &s, int warmup);
// Why a predictor scored nothing: what it was given and the warm-up.
std::string unscored_reason(const PredictorRun &run, const Series &s, int warmup, long inserted,
                            long dropped, const Delivery &delivered);
// One horizon's metrics and, with a covariance, its consistency; `recorded`:
// the source is a recorded track, whose only truth is the measurement.
void score(HorizonRun &h, const Series &s, const MetricsSpec &m, const predictor::Parameters &p,
           bool recorded);

} // namespace chaostrack::scenarios
