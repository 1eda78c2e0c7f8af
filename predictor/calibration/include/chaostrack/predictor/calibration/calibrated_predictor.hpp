#pragma once
// Any predictor with a calibrated prediction region at every horizon, from
// its own past errors. At each prediction the region's shape is the second
// moment S of its last `window` errors at that horizon, and its size the
// radius r of adaptive conformal inference over those errors' scores
// e^T S^-1 e: the scores recomputed under the current S, as Gibbs and
// Candes' calibration scores S_t are. A miss (the outcome's score under the
// S it was issued with, above its r) moves the level. The errors are those
// it can know online, against the measurements, so the region is one for
// the measurement at that time (the runs score it so). It is stated as the
// covariance S r / chi2_d(coverage), whose Gaussian region at `coverage`
// is the conformal region.
#include "chaostrack/predictor/calibration/adaptive_conformal.hpp"
#include "chaostrack/predictor/calibration_spec.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Cholesky>

#include <limits>
#include <memory>
#include <vector>

namespace chaostrack::predictor {

class CalibratedPredictor final : public Predictor {
public:
  // Throws ParameterError for a bad spec (naming the key and value).
  CalibratedPredictor(std::unique_ptr<Predictor> inner, CalibrationSpec spec);
  void prepare(const RunInfo &info) override;
  std::vector<std::string> warnings() const override { return inner_->warnings(); }
  int dimension() const override { return inner_->dimension(); }
  Counters counters() const override { return inner_->counters(); }
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  const Eigen::MatrixXd *covariance() const override { return next_covariance_; }
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  std::vector<std::string> component_labels() const override { return inner_->component_labels(); }
  const Eigen::VectorXd *component_weights() const override { return inner_->component_weights(); }
  bool insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) override;
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override {
    return inner_->set_measurement_covariance(R);
  }
  // Whether the region at the run's horizon of rank `i` (0: the next sample)
  // is the calibrated one, not the predictor's own (or none); decided at its
  // first prediction there: calibrated if the spec says always, or the
  // predictor stated none (automatic).
  bool calibrated(std::size_t i) const;

private:
  struct Issued {
    double target = -std::numeric_limits<double>::infinity(); // -inf: resolved, or none
    Eigen::VectorXd mean;
    Eigen::MatrixXd shape_inverse; // S^-1 when issued: its score's metric
    std::vector<double> radii;     // the experts' when issued
    double radius = 0;
    bool region = false; // a region was stated: an outcome for the levels
  };
  struct Horizon {
    enum class Decision { undecided, own, calibrated } decision = Decision::undecided;
    ConformalLevels levels;
    Eigen::MatrixXd errors; // d x window, a ring
    long errors_seen = 0;
    Eigen::MatrixXd second_moment; // the sum of e e^T over the ring
    std::vector<Issued> pending;   // a ring of issued predictions
    std::size_t next_slot = 0;
    Eigen::MatrixXd region; // the stated covariance
  };
  // The region for a prediction of `h` at `target`: its covariance, or null.
  const Eigen::MatrixXd *issue(Horizon &h, double target,
                               const Eigen::Ref<const Eigen::VectorXd> &mean,
                               const Eigen::MatrixXd *own);
  void resolve(double t, const Eigen::Ref<const Eigen::VectorXd> &z);
  void add_error(Horizon &h, const Eigen::VectorXd &e);

  std::unique_ptr<Predictor> inner_;
  CalibrationSpec spec_;
  std::vector<Horizon> horizons_;
  double chi2_ = 0;
  long min_errors_ = 0;
  const Eigen::MatrixXd *next_covariance_ = nullptr;
  Eigen::MatrixXd shape_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd error_;
  std::vector<double> scores_;
};

} // namespace chaostrack::predictor
