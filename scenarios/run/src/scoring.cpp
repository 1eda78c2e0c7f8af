// Scoring a run's predictions: from which row each horizon counts, against
// what (the truth, or a recorded track's measurement with P + R), and why a
// predictor that scored nothing did.
#include "scoring.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace chaostrack::scenarios {
namespace {

// On a recorded track the only truth is the measurement: a prediction's
// error against it has covariance P + R, R the measurement's: the radar's
// converted covariance where the run gives one, else the R the predictor
// declares (its measurement_noise, a std per axis); P alone if it declares
// none (an analogue's spread of measured futures is one for the measurement).
std::optional<Eigen::MatrixXd> with_measurement_covariance(const HorizonRun &h, const Series &s,
                                                           const predictor::Parameters &p) {
  const auto n = h.covariance.rows(), d = h.prediction.cols();
  const bool radar = s.measurement_covariance.size() > 0;
  if (!radar && !p.has("measurement_noise"))
    return h.covariance; // it declares no noise: its covariance as one for the measurement
  Eigen::MatrixXd total = h.covariance;
  const auto sigma = p.per_axis("measurement_noise", 1.0, static_cast<int>(d));
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index a = 0; a < d; ++a)
      if (radar && s.covariance_valid[static_cast<std::size_t>(k)])
        for (Eigen::Index b = 0; b < d; ++b)
          total(k, b * d + a) += s.measurement_covariance(k, b * d + a);
      else
        total(k, a * d + a) +=
            sigma[static_cast<std::size_t>(a)] * sigma[static_cast<std::size_t>(a)];
  return total;
}

} // namespace

// The row from which each horizon is scored: a prediction h samples ahead
// counts if it was issued at or after the sample the first scored h = 1
// prediction was issued at (that one predicts row `first`, issued at first - 1).
void set_first_scored(PredictorRun &run, const Series &s, int warmup) {
  const auto &next = run.next();
  const auto n = static_cast<int>(next.predicted.size());
  int first = warmup;
  while (first < n && !(next.predicted[first] && s.truth_valid[first]))
    ++first;
  for (auto &h : run.horizons)
    h.first_scored = h.horizon == 1 ? warmup : std::max(warmup, first - 1 + h.horizon);
}

// Why a predictor scored nothing: what it was given and the warm-up.
std::string unscored_reason(const PredictorRun &run, const Series &s, int warmup, long inserted,
                            long dropped, const Delivery &delivered) {
  const auto n = static_cast<long>(s.size());
  const long missing = std::count(s.measured_valid.begin(), s.measured_valid.end(), false);
  const long on_time = std::count(delivered.on_time.begin(), delivered.on_time.end(), true);
  std::string why = fmt::format("{} scored none of the {} samples: {} measurements on time, {} "
                                "missing, {} dropped as late",
                                run.name, n, on_time, missing, dropped);
  // Arriving after the last step, or more than kMaxLateSamples late.
  if (const long never = n - missing - on_time - inserted - dropped; never > 0)
    why += fmt::format(", {} never delivered", never);
  why += fmt::format("; warmup {}", warmup);
  if (run.parameters.has("window"))
    why += fmt::format("; its window of {} samples may be longer than the run",
                       run.parameters.number("window", 0));
  return why;
}

namespace {

// Which rows of `h` hold a region of these sources.
std::vector<bool> rows_of(const HorizonRun &h,
                          std::initializer_list<predictor::RegionSource> sources) {
  std::vector<bool> rows(h.predicted.size(), false);
  for (std::size_t k = 0; k < rows.size(); ++k)
    rows[k] = h.covariance_valid[k] &&
              std::find(sources.begin(), sources.end(), h.region_source[k]) != sources.end();
  return rows;
}

// Every region together: the shares of the samples scored against the truth
// that each source rests on; coverage, sharpness and the interval score,
// each region against its own reference (a whole-space region covers and
// has no size).
void summarise_regions(HorizonRun &h, const Series &s) {
  using predictor::RegionSource;
  auto &g = h.regions;
  g = {};
  g.of = h.against_truth.scored;
  for (std::size_t k = static_cast<std::size_t>(std::max(h.first_scored, 0));
       k < h.predicted.size(); ++k) {
    if (!h.predicted[k] || !s.truth_valid[k] || h.covariance.size() == 0 || !h.covariance_valid[k])
      continue;
    switch (h.region_source[k]) {
    case RegionSource::own:
      ++g.own;
      break;
    case RegionSource::calibrated:
      ++g.calibrated;
      break;
    case RegionSource::corrected:
      ++g.corrected;
      break;
    case RegionSource::whole_space:
      ++g.whole_space;
      if (s.measured_valid[k]) { // it covers whatever comes
        ++g.scored;
        ++g.covered;
      }
      break;
    case RegionSource::none:
      break;
    }
  }
  double sharpness = 0, score = 0;
  for (const auto &c : {h.consistency, h.calibrated_consistency})
    if (c && c->scored > 0) {
      g.scored += c->scored;
      g.covered += static_cast<std::size_t>(std::lround(c->coverage_95 * double(c->scored)));
      g.finite += c->scored;
      sharpness += c->sharpness_95 * double(c->scored);
      score += c->interval_score * double(c->scored);
    }
  if (g.finite > 0) {
    g.sharpness_95 = sharpness / double(g.finite);
    g.interval_score = score / double(g.finite);
  }
}

} // namespace

void score(HorizonRun &h, const Series &s, const MetricsSpec &m, const predictor::Parameters &p,
           bool recorded) {
  using predictor::RegionSource;
  metrics::MetricOptions options = m.options;
  options.warmup = h.first_scored;
  h.against_truth = metrics::evaluate(h.prediction, h.predicted, s.truth, s.truth_valid, options);
  if (m.against_measurements)
    h.against_measurements =
        metrics::evaluate(h.prediction, h.predicted, s.measured, s.measured_valid, options);
  if (h.covariance.size() == 0)
    return;
  // The calibrated regions: for the measurement, from errors against it.
  const auto calibrated = rows_of(h, {RegionSource::calibrated, RegionSource::corrected});
  if (std::find(calibrated.begin(), calibrated.end(), true) != calibrated.end())
    h.calibrated_consistency = metrics::evaluate_consistency(
        h.prediction, h.predicted, h.covariance, calibrated, s.measured, s.measured_valid, options);
  const auto own = rows_of(h, {RegionSource::own});
  if (std::find(own.begin(), own.end(), true) != own.end()) {
    if (!recorded) {
      h.consistency = metrics::evaluate_consistency(h.prediction, h.predicted, h.covariance, own,
                                                    s.truth, s.truth_valid, options);
    } else if (const auto total = with_measurement_covariance(h, s, p)) {
      h.consistency = metrics::evaluate_consistency(h.prediction, h.predicted, *total, own,
                                                    s.measured, s.measured_valid, options);
      h.consistency_against = s.measurement_covariance.size() > 0 || p.has("measurement_noise")
                                  ? "the measurement, with P + R"
                                  : "the measurement (P alone: it declares no noise)";
    }
  }
  summarise_regions(h, s);
}

std::vector<bool> own_regions(const HorizonRun &h) {
  if (h.covariance.size() == 0)
    return std::vector<bool>(h.predicted.size(), false);
  return rows_of(h, {predictor::RegionSource::own});
}

std::vector<bool> scored_rows(const HorizonRun &h, const Series &s) {
  const auto n = static_cast<std::size_t>(s.truth.rows());
  std::vector<bool> rows(n, false);
  for (std::size_t k = static_cast<std::size_t>(std::max(h.first_scored, 0));
       k < n && k < h.predicted.size(); ++k)
    rows[k] = s.truth_valid[k] && h.predicted[k];
  return rows;
}

std::size_t RunResult::common_count(std::size_t i) const {
  return i < common.size()
             ? static_cast<std::size_t>(std::count(common[i].begin(), common[i].end(), true))
             : 0;
}

std::size_t RunResult::any_count(std::size_t i) const {
  return i < scored_by_any.size() ? static_cast<std::size_t>(std::count(
                                        scored_by_any[i].begin(), scored_by_any[i].end(), true))
                                  : 0;
}

void score_common_samples(RunResult &result) {
  result.common.clear();
  result.scored_by_any.clear();
  if (result.predictors.size() < 2)
    return;
  const auto &s = result.series;
  metrics::MetricOptions options = result.resolved.metrics.options;
  options.warmup = 0; // the rows say what is scored
  for (std::size_t i = 0; i < result.predictors.front().horizons.size(); ++i) {
    std::vector<bool> all, any;
    for (const auto &p : result.predictors) {
      const auto rows = scored_rows(p.horizons[i], s);
      if (all.empty()) {
        all = any = rows;
        continue;
      }
      for (std::size_t k = 0; k < rows.size(); ++k) {
        all[k] = all[k] && rows[k];
        any[k] = any[k] || rows[k];
      }
    }
    for (auto &p : result.predictors)
      p.horizons[i].on_common =
          metrics::evaluate(p.horizons[i].prediction, all, s.truth, s.truth_valid, options);
    result.common.push_back(std::move(all));
    result.scored_by_any.push_back(std::move(any));
  }
}

std::vector<double> squared_error_differential(const HorizonRun &a, const HorizonRun &b,
                                               const Series &s, const std::vector<bool> &rows) {
  std::vector<double> d;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k])
      d.push_back((a.prediction.row(static_cast<Eigen::Index>(k)) -
                   s.truth.row(static_cast<Eigen::Index>(k)))
                      .squaredNorm() -
                  (b.prediction.row(static_cast<Eigen::Index>(k)) -
                   s.truth.row(static_cast<Eigen::Index>(k)))
                      .squaredNorm());
  return d;
}

std::vector<double> squared_error_differential(const HorizonRun &a, const HorizonRun &b,
                                               const Series &s) {
  std::vector<double> d;
  for (Eigen::Index k = std::max(a.first_scored, b.first_scored); k < s.truth.rows(); ++k)
    if (s.truth_valid[static_cast<std::size_t>(k)] && a.predicted[static_cast<std::size_t>(k)] &&
        b.predicted[static_cast<std::size_t>(k)])
      d.push_back((a.prediction.row(k) - s.truth.row(k)).squaredNorm() -
                  (b.prediction.row(k) - s.truth.row(k)).squaredNorm());
  return d;
}

} // namespace chaostrack::scenarios
