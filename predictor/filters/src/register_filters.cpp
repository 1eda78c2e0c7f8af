#include "chaostrack/predictor/filters/imm.hpp"
#include "chaostrack/predictor/filters/kalman.hpp"
#include "chaostrack/predictor/filters/particle_filter.hpp"
#include "chaostrack/predictor/filters/persistence.hpp"
#include "chaostrack/predictor/filters/radar_filter.hpp"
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
  const auto three_axes = [](const std::string &name, int axes) {
    if (axes != 3)
      throw std::invalid_argument(
          fmt::format("predictor '{}' needs 3 axes (x, y, z), the source has {}", name, axes));
  };
  registry.add(
      whole_type("imm",
                 "IMM of constant velocity, the coordinated turn and optionally constant "
                 "acceleration (3 axes)",
                 ImmParameters::parameters(),
                 [three_axes](const ImmParameters &m, int axes) -> std::unique_ptr<Predictor> {
                   three_axes("imm", axes);
                   return std::make_unique<RefilteredPredictor<ImmPredictor>>(ImmPredictor(m));
                 }));
  // The filters on a radar's own readings: three motion models x EKF, UKF.
  const auto needs_raw = [](const Parameters &p) {
    const auto it = p.values().find("measurement");
    const auto *v = it == p.values().end() ? nullptr : std::get_if<std::string>(&it->second);
    return !v || *v != "converted";
  };
  for (const auto update : {RadarUpdate::ekf, RadarUpdate::ukf})
    for (const auto motion : {MotionModel::cv, MotionModel::ca, MotionModel::ct}) {
      const std::string filter = update == RadarUpdate::ekf ? "EKF" : "UKF (cubature by default)";
      const std::string model = motion == MotionModel::cv   ? "Constant-velocity"
                                : motion == MotionModel::ca ? "Constant-acceleration"
                                                            : "Coordinated-turn";
      const std::string name =
          fmt::format("{}-{}", to_string(motion), update == RadarUpdate::ekf ? "ekf" : "ukf");
      auto type = whole_type(
          name,
          model + " " + filter +
              " on a radar's range, azimuth, elevation (and range rate), or on its converted or "
              "unbiased converted points (3 axes)",
          RadarFilterParameters::parameters(motion, update),
          [name, motion, update, three_axes](const RadarFilterParameters &m,
                                             int axes) -> std::unique_ptr<Predictor> {
            three_axes(name, axes);
            RadarFilterParameters with = m;
            with.motion = motion;
            with.update = update;
            return std::make_unique<RefilteredPredictor<RadarFilter>>(RadarFilter(with));
          });
      type.needs_raw_readings = needs_raw;
      registry.add(std::move(type));
    }
  auto pf = whole_type(
      "pf",
      "Bootstrap particle filter, constant velocity, on a radar's range, "
      "azimuth, elevation (and range rate) (3 axes)",
      ParticleFilterParameters::parameters(),
      [three_axes](const ParticleFilterParameters &m, int axes) -> std::unique_ptr<Predictor> {
        three_axes("pf", axes);
        return std::make_unique<RefilteredPredictor<ParticleFilter>>(ParticleFilter(m));
      });
  pf.needs_raw_readings = [](const Parameters &) { return true; };
  registry.add(std::move(pf));
}

} // namespace chaostrack::predictor
