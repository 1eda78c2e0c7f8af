#include "chaostrack/predictor/filters/imm.hpp"
#include "chaostrack/predictor/filters/kalman.hpp"
#include "chaostrack/predictor/filters/persistence.hpp"
#include "chaostrack/predictor/filters/polar_ekf.hpp"
#include "chaostrack/predictor/filters/refiltering.hpp"
#include "chaostrack/predictor/filters/singer.hpp"

#include <fmt/format.h>

namespace chaostrack::predictor {
namespace {
struct NoOptions {};
} // namespace

std::optional<double> PersistencePredictor::step(double t, std::optional<double> value, double) {
  if (value) {
    last_ = value;
    last_t_ = t;
  }
  return last_;
}

bool PersistencePredictor::insert(double t, double value) {
  if (!last_ || t > last_t_) { // newer than the last measurement: the last one now
    last_ = value;
    last_t_ = t;
  }
  return true; // an older one changes nothing
}

bool PersistencePredictor::forecast(const std::vector<double> &times, ScalarForecast &out) {
  if (!last_)
    return false;
  out.mean.assign(times.size(), *last_);
  out.variance.clear();
  return true;
}

void register_filters(PredictorRegistry &registry) {
  static const ParameterTable<NoOptions> none;
  registry.add(per_axis_type("persistence", "Next = the last measurement", none,
                             [](const NoOptions &) -> std::unique_ptr<ScalarPredictor> {
                               return std::make_unique<PersistencePredictor>();
                             }));
  registry.add(per_axis_type("cv-kalman",
                             "Constant-velocity Kalman filter per axis (white-noise acceleration)",
                             KalmanParameters::parameters(),
                             [](const KalmanParameters &k) -> std::unique_ptr<ScalarPredictor> {
                               return std::make_unique<RefilteredScalar<ConstantVelocityKalman>>(
                                   ConstantVelocityKalman(k));
                             }));
  registry.add(per_axis_type(
      "ca-kalman", "Constant-acceleration Kalman filter per axis (Wiener-process acceleration)",
      KalmanParameters::parameters(),
      [](const KalmanParameters &k) -> std::unique_ptr<ScalarPredictor> {
        return std::make_unique<RefilteredScalar<ConstantAccelerationKalman>>(
            ConstantAccelerationKalman(k));
      }));
  registry.add(per_axis_type(
      "singer",
      "Singer filter per axis: acceleration as a Gauss-Markov process (time constant tau)",
      SingerParameters::parameters(),
      [](const SingerParameters &s) -> std::unique_ptr<ScalarPredictor> {
        return std::make_unique<RefilteredScalar<SingerFilter>>(
            SingerFilter(s, SingerFilter::Model::singer));
      }));
  registry.add(per_axis_type("current-statistical",
                             "Current statistical model per axis: Singer about the current "
                             "acceleration, adaptive variance",
                             SingerParameters::current_statistical_parameters(),
                             [](const SingerParameters &s) -> std::unique_ptr<ScalarPredictor> {
                               return std::make_unique<RefilteredScalar<SingerFilter>>(
                                   SingerFilter(s, SingerFilter::Model::current_statistical));
                             }));
  registry.add(
      whole_type("imm",
                 "IMM of constant velocity, the coordinated turn and optionally constant "
                 "acceleration (3 axes)",
                 ImmParameters::parameters(),
                 [](const ImmParameters &m, int axes) -> std::unique_ptr<Predictor> {
                   if (axes != 3)
                     throw std::invalid_argument(fmt::format(
                         "predictor 'imm' needs 3 axes (x, y, z), the source has {}", axes));
                   return std::make_unique<RefilteredPredictor<ImmPredictor>>(ImmPredictor(m));
                 }));
  auto ekf =
      whole_type("cv-ekf",
                 "Constant-velocity EKF on a radar's range, azimuth, elevation (and range "
                 "rate), or on its converted points (3 axes)",
                 PolarEkfParameters::parameters(),
                 [](const PolarEkfParameters &m, int axes) -> std::unique_ptr<Predictor> {
                   if (axes != 3)
                     throw std::invalid_argument(fmt::format(
                         "predictor 'cv-ekf' needs 3 axes (x, y, z), the source has {}", axes));
                   return std::make_unique<RefilteredPredictor<PolarEkf>>(PolarEkf(m));
                 });
  ekf.needs_raw_readings = [](const Parameters &p) {
    const auto it = p.values().find("measurement");
    const auto *v = it == p.values().end() ? nullptr : std::get_if<std::string>(&it->second);
    return !v || *v != "converted";
  };
  registry.add(std::move(ekf));
}

} // namespace chaostrack::predictor
