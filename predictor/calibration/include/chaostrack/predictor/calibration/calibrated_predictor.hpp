#pragma once
// Any predictor with a calibrated prediction region at every horizon, from
// its own past errors. At each prediction the region's shape is the second
// moment S of its last `window` errors at that horizon, and its size the
// radius r over those errors' scores e^T S^-1 e, recomputed under the
// current S as Gibbs and Candes' calibration scores S_t are, by quantile
// tracking, ACI or AgACI (adaptive_conformal.hpp). The outcome (its score
// under the S it was issued with, against its r) moves r. The errors are
// those it can know online, against the measurements, so the region is one
// for the measurement at that time (the runs score it so). It is stated as
// the covariance S r / chi2_d(coverage), whose Gaussian region at
// `coverage` is the conformal region.
//
// Decided per prediction, at every horizon: the calibration learns from
// every prediction, so its region is ready whenever it is needed. In
// automatic mode a predictor's own covariance P is used where it states one
// and it has not proved overconfident: over its last `window` outcomes at
// that horizon (h samples ahead: n / h of them independent, misses / h), the
// measurement outside the `coverage` region of P + R (R the measurement's
// covariance, where the run knows it) no more often than a binomial(n / h,
// alpha) count exceeds with probability 1e-5, and, once `window` outcomes
// are known, missing at most alpha + 0.1 of them. Past that it is replaced
// by the calibrated region at that horizon for the rest of the run.
#include "chaostrack/predictor/calibration/adaptive_conformal.hpp"
#include "chaostrack/predictor/calibration_spec.hpp"
#include "chaostrack/predictor/predictor.hpp"
#include "chaostrack/predictor/region_source.hpp"

#include <Eigen/Cholesky>

#include <cstdint>
#include <deque>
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
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override;
  // The inner predictor's; an associated step's outcome for the regions is
  // the detections' weighted mean.
  const Eigen::VectorXd *estimate() const override { return inner_->estimate(); }
  bool takes_raw_readings() const override { return inner_->takes_raw_readings(); }
  bool set_raw_reading(const RawReading &reading) override {
    return inner_->set_raw_reading(reading);
  }
  bool takes_associated() const override { return inner_->takes_associated(); }
  const Eigen::VectorXd *step_associated(double t,
                                         const Eigen::Ref<const Eigen::MatrixXd> &detections,
                                         const std::vector<double> &beta, double beta_none,
                                         double t_next) override;
  // The source of the region issued last at the run's horizon of rank `i`
  // (0: the next sample): read after step() for rank 0, after forecast()
  // for the others.
  RegionSource issued(std::size_t i) const;

private:
  struct Issued {
    double target = -std::numeric_limits<double>::infinity(); // -inf: resolved, or none
    Eigen::VectorXd mean;
    Eigen::MatrixXd shape_inverse; // S^-1 when issued: its score's metric
    std::vector<double> radii;     // the experts' when issued (quantile tracking: its step)
    double radius = 0;
    bool region = false;         // a calibrated region was computed: an outcome for r
    bool own = false;            // an own covariance was stated: an outcome for the trust test
    Eigen::MatrixXd own_inverse; // (P + R)^-1 when issued
  };
  struct Horizon {
    ConformalLevels levels;
    Eigen::MatrixXd errors; // d x window, a ring
    long errors_seen = 0;
    Eigen::MatrixXd second_moment; // the sum of e e^T over the ring
    std::vector<Issued> pending;   // a ring of issued predictions
    std::size_t next_slot = 0;
    Eigen::MatrixXd region;      // the stated covariance
    std::deque<bool> own_misses; // the own region's last `window` outcomes
    long own_missed = 0;         // misses among them
    bool own_trusted = true;
    RegionSource last = RegionSource::none;
    int ahead = 1; // samples
  };
  // The region for a prediction of `h` at `target`: its covariance, or null.
  const Eigen::MatrixXd *issue(Horizon &h, double target,
                               const Eigen::Ref<const Eigen::VectorXd> &mean,
                               const Eigen::MatrixXd *own);
  // The calibrated region into h.region; false if too few errors yet.
  bool calibrate(Horizon &h, Issued &slot);
  void resolve(double t, const Eigen::Ref<const Eigen::VectorXd> &z);
  // After the inner step: the region of its prediction `next` for t_next.
  const Eigen::VectorXd *issue_next(const Eigen::VectorXd *next, double t_next);
  void judge_own(Horizon &h, bool miss);
  void add_error(Horizon &h, const Eigen::VectorXd &e);

  std::unique_ptr<Predictor> inner_;
  CalibrationSpec spec_;
  std::vector<Horizon> horizons_;
  double chi2_ = 0;
  long min_errors_ = 0;
  // The most misses of the own region among n outcomes (index n) that a
  // consistent one exceeds with probability at most 1 %.
  std::vector<long> most_misses_;
  Eigen::MatrixXd measurement_covariance_; // R, where known (empty: unknown)
  const Eigen::MatrixXd *next_covariance_ = nullptr;
  Eigen::MatrixXd shape_, own_total_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd error_;
  std::vector<double> scores_;
};

} // namespace chaostrack::predictor
