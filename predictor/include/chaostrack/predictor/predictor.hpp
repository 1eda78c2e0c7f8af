#pragma once
// The online predictor interface the runner drives: one sample at a time, a
// timestamped observation (possibly missing) in, the prediction of the next
// sample out; after a step, predictions at later times (the horizons) and,
// where the predictor states one, the predicted covariance. The paper
// predicts each coordinate independently, so scalar per-axis predictors
// compose into a multi-axis one.
#include <Eigen/Core>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::predictor {

// What a predictor counts while it runs (identifications, fallbacks,
// dictionary sizes, the embedding it chose...): one value per axis, or one.
using Counters = std::map<std::string, std::vector<double>>;

// Predictions of one coordinate at later times: mean[i] at times[i]; the
// variances, one per time, or none (empty) if the predictor states none.
struct ScalarForecast {
  std::vector<double> mean, variance;
};

// Predictions of every axis at later times: column i of `mean` at times[i];
// one covariance (dimension() square) per time, or none (empty).
struct Forecast {
  Eigen::MatrixXd mean;
  std::vector<Eigen::MatrixXd> covariance;
};

class ScalarPredictor {
public:
  virtual ~ScalarPredictor() = default;
  // Its counters, one value each.
  virtual std::vector<std::pair<std::string, double>> counters() const { return {}; }
  // Feeds the sample at time t (nullopt: missing) and returns the prediction
  // of the value at t_next > t, or nullopt while it cannot predict yet.
  virtual std::optional<double> step(double t, std::optional<double> value, double t_next) = 0;
  // The variance of the last step's prediction, if the predictor states one.
  virtual std::optional<double> variance() const { return std::nullopt; }
  // After a step that predicted: the predictions at `times` (ascending, each
  // after the step's t), from what the predictor knew then; the next step is
  // unchanged by it. Reuses `out`'s storage. Returns false if it cannot
  // (the default: a predictor of the next sample only).
  virtual bool forecast(const std::vector<double> &times, ScalarForecast &out);

  // Late measurements (a sensor latency). Before the first step: the most samples a
  // measurement of this run may arrive late (0: all in order), so that a
  // predictor keeps what it needs.
  virtual void expect_late(int /*samples*/) {}
  // A measurement taken at t <= the last step's t, which arrived late; it
  // counts from the next step on. False (the default) if the predictor
  // cannot take it, or t is older than what it keeps: the run drops and
  // counts it.
  virtual bool insert(double /*t*/, double /*value*/) { return false; }
  // The variance of the measurement the next step() or insert() gets, where
  // the sensor states one (a radar's converted covariance); false (the
  // default) if the predictor keeps its own.
  virtual bool set_measurement_variance(double /*variance*/) { return false; }

  // A tracker's data association. The estimate of the value at the last
  // step's t after that step (filtered), where the predictor keeps one.
  virtual std::optional<double> estimate() const { return std::nullopt; }
  // True if step_associated updates exactly from several detections (the
  // Kalman family); false (the default) if it only takes their weighted mean.
  virtual bool takes_associated() const { return false; }
  // The step with several detections at t, values[i] the target's with
  // probability beta[i] and none with beta_none (PDA; Bar-Shalom, Daum and
  // Huang 2009, Eqs. (25)-(37)). The default steps with the beta-weighted
  // mean of the values (with none where beta_none = 1).
  virtual std::optional<double> step_associated(double t, const std::vector<double> &values,
                                                const std::vector<double> &beta, double beta_none,
                                                double t_next);
};

// The doc of a filter's measurement_noise, one for every filter that takes
// the sensor's covariance in its place (set_measurement_covariance).
inline constexpr const char *kMeasurementNoiseDoc =
    "std of the position measurement; unused where the sensor states each measurement's "
    "covariance (a radar with covariance: true), which the filter takes in its place";

// What a run tells its predictors before the first step.
struct RunInfo {
  double interval = 0;              // s between samples
  std::vector<int> horizons = {1};  // samples ahead the run scores, ascending, 1 first
  std::vector<std::string> axes;    // e.g. x, y, z
  int late_samples = 0;             // the most samples a measurement arrives late (0: in order)
  std::string label;                // its name in this run's outputs (messages name it so)
  std::vector<double> sample_times; // every sample's time, where the run knows them (a
                                    // forecast's times are these, not t + h dt)
  // The sensor's stated noise covariance (d x d) where the run knows one for
  // every measurement (a Gaussian position sensor's sigmas); empty otherwise.
  // A radar that states each measurement's covariance gives it per step
  // (set_measurement_covariance) instead.
  Eigen::MatrixXd measurement_covariance;
};

// A measurement in its sensor's own space, beside the converted point every
// predictor gets: a radar's range, azimuth (from x towards y) and elevation
// (above the x-y plane) about its site, the range rate where it reads one,
// and its noise there. What a filter on raw readings (an EKF) takes.
struct RawReading {
  std::string sensor = "radar";                                   // the sensor's id
  Eigen::Vector3d site = Eigen::Vector3d::Zero();                 // m
  double range = 0, azimuth = 0, elevation = 0;                   // m, rad, rad
  std::optional<double> range_rate;                               // m/s
  double range_sigma = 0, azimuth_sigma = 0, elevation_sigma = 0; // m, rad, rad
  std::optional<double> range_rate_sigma;                         // m/s
};

class Predictor {
public:
  virtual ~Predictor() = default;
  // Called once before the first step (an external process starts here).
  virtual void prepare(const RunInfo &) {}
  // After prepare: what it wants the user told once about this run, e.g.
  // that it takes no late measurements though some will arrive late.
  virtual std::vector<std::string> warnings() const { return {}; }
  virtual int dimension() const = 0;
  virtual Counters counters() const { return {}; }
  // `observation` holds dimension() values, meaningful only if `valid`.
  // Returns the prediction, owned by the predictor and valid until the next
  // call (so a step needs no allocation), or nullptr while it cannot predict.
  virtual const Eigen::VectorXd *step(double t,
                                      const Eigen::Ref<const Eigen::VectorXd> &observation,
                                      bool valid, double t_next) = 0;
  // The covariance of the last step's prediction (owned by the predictor,
  // valid until the next call), or nullptr if the predictor states none.
  virtual const Eigen::MatrixXd *covariance() const { return nullptr; }
  // As ScalarPredictor::forecast, for every axis.
  virtual bool forecast(const std::vector<double> &times, Forecast &out);
  // The weights it gives its components after the last step (a mixture's
  // members, an IMM's modes), one per component_labels() entry, for the
  // plots and the video; nullptr if it has none (or none yet). The labels are
  // fixed once prepare() has run.
  virtual std::vector<std::string> component_labels() const { return {}; }
  virtual const Eigen::VectorXd *component_weights() const { return nullptr; }
  // As ScalarPredictor::insert and set_measurement_variance, for every axis:
  // a late measurement, and the covariance (d x d) of the next one.
  virtual bool insert(double /*t*/, const Eigen::Ref<const Eigen::VectorXd> & /*observation*/) {
    return false;
  }
  virtual bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> & /*R*/) {
    return false;
  }
  // As ScalarPredictor's, for every axis: the filtered estimate at the last
  // step's t (nullptr if none), and the step with several detections (the
  // columns of `detections`, weights beta and beta_none). The default
  // step_associated steps with their weighted mean.
  virtual const Eigen::VectorXd *estimate() const { return nullptr; }
  // Raw readings: true if it takes them (set_raw_reading) in place of the
  // converted point; then the raw reading of the measurement the next
  // step() or insert() gets, where the sensor gives one. A scenario refuses
  // such a predictor on a sensor that gives none (PredictorType::raw_readings).
  virtual bool takes_raw_readings() const { return false; }
  virtual bool set_raw_reading(const RawReading & /*reading*/) { return false; }
  virtual bool takes_associated() const { return false; }
  virtual const Eigen::VectorXd *
  step_associated(double t, const Eigen::Ref<const Eigen::MatrixXd> &detections,
                  const std::vector<double> &beta, double beta_none, double t_next);
};

// The beta-weighted mean of the columns of `detections`, normalised by
// 1 - beta_none; false (mean untouched) if no detection weighs anything.
bool weighted_detection(const Eigen::Ref<const Eigen::MatrixXd> &detections,
                        const std::vector<double> &beta, Eigen::VectorXd &mean);

// One scalar predictor per axis; predicts only once every axis does.
class PerAxisPredictor final : public Predictor {
public:
  explicit PerAxisPredictor(std::vector<std::unique_ptr<ScalarPredictor>> axes);
  void prepare(const RunInfo &info) override; // tells each axis RunInfo::late_samples
  int dimension() const override { return static_cast<int>(axes_.size()); }
  Counters counters() const override; // each axis's, in axis order
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  // Diagonal: the axes' variances, if every axis states one.
  const Eigen::MatrixXd *covariance() const override;
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  // Taken if every axis takes it.
  bool insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) override;
  // The diagonal, one variance per axis (the axes are independent: the
  // cross-axis terms are not used); true if every axis takes its own.
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override;
  // Where every axis keeps one / takes them exactly; else as the default.
  const Eigen::VectorXd *estimate() const override;
  bool takes_associated() const override;
  const Eigen::VectorXd *step_associated(double t,
                                         const Eigen::Ref<const Eigen::MatrixXd> &detections,
                                         const std::vector<double> &beta, double beta_none,
                                         double t_next) override;

private:
  // Steps each axis by step_axis(a) and gathers the prediction (every axis
  // or none).
  template <class StepAxis> const Eigen::VectorXd *step_each(StepAxis &&step_axis);
  std::vector<std::unique_ptr<ScalarPredictor>> axes_;
  mutable Eigen::VectorXd estimate_;
  std::vector<double> axis_values_;
  Eigen::VectorXd prediction_;
  mutable Eigen::MatrixXd covariance_; // filled when asked for
  bool predicted_ = false;
  ScalarForecast axis_forecast_;
};

} // namespace chaostrack::predictor
