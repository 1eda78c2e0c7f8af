#include "chaostrack/scenarios/file/expectation.hpp"

#include <fmt/format.h>

namespace chaostrack::scenarios {
namespace {

using C = ExpectationContext;
const std::vector<C> kAll{C::run, C::comparison, C::sweep};
const std::vector<C> kTracking{C::tracking, C::sweep};
const std::vector<C> kTrackingRun{C::tracking}; // not kept per case in a sweep

} // namespace

const std::vector<ExpectationMetric> &expectation_metrics() {
  static const std::vector<ExpectationMetric> list{
      {"rmse_3d",
       "m",
       "3-D RMSE against the truth (a tracker: of the holding tracks' predictions)",
       false,
       true,
       {C::run, C::comparison, C::sweep, C::tracking}},
      {"max_error_3d", "m", "largest 3-D error", false, true, kAll},
      {"fraction_above_threshold",
       "",
       "fraction of 3-D errors above metrics.threshold",
       false,
       false,
       {C::run, C::comparison}},
      {"rmse", "m", "RMSE of one axis", true, false, {C::run, C::comparison}},
      {"mae", "m", "mean absolute error of one axis", true, false, {C::run, C::comparison}},
      {"mse", "m^2", "mean squared error of one axis", true, false, {C::run, C::comparison}},
      {"r2",
       "",
       "coefficient of determination of one axis",
       true,
       false,
       {C::run, C::comparison},
       false},
      {"nees", "",
       "mean NEES of the predictor's own covariance (its dimension when consistent); none for "
       "calibrated regions",
       false, true, kAll, false},
      {"coverage_95", "",
       "fraction of references inside the 95 % region (own: the truth; calibrated: the "
       "measurement)",
       false, true, kAll, false},
      {"sharpness_95",
       "m",
       "mean geometric-mean semi-axis of the 95 % region, over the finite regions",
       false,
       true,
       {C::run, C::sweep},
       false},
      {"interval_score",
       "m",
       "mean interval score of each axis' 95 % interval, summed over the axes (Gneiting and "
       "Raftery 2007, Eq. 43)",
       false,
       true,
       {C::run, C::sweep},
       false},
      {"whole_space_share",
       "",
       "fraction of the regions that are the whole space",
       false,
       true,
       {C::run, C::sweep},
       false},
      {"region_rests_on",
       "",
       "fraction of the scored samples with a region",
       false,
       true,
       {C::run},
       false},
      {"gospa", "m", "a tracker's mean GOSPA per scan", false, false, kTracking},
      {"gospa_localisation", "m^p", "mean localisation part of GOSPA^p per scan", false, false,
       kTrackingRun},
      {"gospa_missed", "m^p", "mean missed-target part of GOSPA^p per scan (c^p / 2 each)", false,
       false, kTracking},
      {"gospa_false", "m^p", "mean false-track part of GOSPA^p per scan (c^p / 2 each)", false,
       false, kTracking},
      {"ospa", "m", "a tracker's mean OSPA per scan", false, false, kTrackingRun},
      {"track_breaks", "", "times a held target lost its track, over every target", false, false,
       kTracking},
      {"id_switches", "", "times a target's holding track changed, over every target", false, false,
       kTracking},
      {"false_tracks", "", "confirmed tracks held to no target most of their life", false, false,
       kTracking},
      {"step_time_median_us", "us", "median wall time of a step", false, false, {C::run}},
      {"step_time_p95_us", "us", "95th percentile of a step's wall time", false, false, {C::run}},
      {"step_time_mean_us",
       "us",
       "mean wall time of a step",
       false,
       false,
       {C::run, C::comparison}},
  };
  return list;
}

const ExpectationMetric *find_expectation_metric(const std::string &name) {
  for (const auto &m : expectation_metrics())
    if (m.name == name)
      return &m;
  return nullptr;
}

std::string expectation_subject(const Expectation &e) {
  std::string s = e.metric;
  if (!e.axis.empty())
    s += "[" + e.axis + "]";
  if (e.horizon != 1)
    s += fmt::format(" @h{}", e.horizon);
  return s;
}

} // namespace chaostrack::scenarios
