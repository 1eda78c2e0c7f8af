#pragma once
// Room filters: the reference predictors a tracking engineer uses (persistence, Kalman, IMM).
// An interacting multiple model filter (Blom and Bar-Shalom 1988; Bar-Shalom,
// Li, Kirubarajan, "Estimation with Applications to Tracking and Navigation",
// Sections 11.6-11.7) over two models of different state sizes:
//   CV: [x vx y vy z vz] (6), white-noise acceleration on every axis;
//   CT: [x vx y vy omega z vz] (7), the horizontal coordinated turn with an
//       unknown turn rate omega (an EKF), constant velocity in height.
// Mixing happens in the larger (CT) space: a CV estimate enters it with
// omega = 0 and variance initial_turn_rate_sd^2, and the CT estimate enters
// the CV space by dropping omega. The prediction of the next sample is the
// mode-probability-weighted mean of both models' predictions, its covariance
// the mixture's (Bar-Shalom 11.6.7: each model's covariance plus the spread
// of the means). A horizon of h samples predicts each model h steps of the
// sample interval without measurements and weighs them by (Pi^T)^h mu, which
// at h = 1 is the step's own prediction.
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <vector>

namespace chaostrack::predictor {

struct ImmParameters {
  double cv_process_noise = 1.0;     // acceleration std, m/s^2
  double ct_process_noise = 0.5;     // acceleration std in the turn model, m/s^2
  double turn_rate_noise = 0.05;     // std of the turn-rate change, rad/s per s
  double measurement_noise = 1.0;    // position std, m; > 0
  double stay_probability = 0.95;    // p_ii of the Markov chain, in (0, 1)
  double initial_turn_rate_sd = 0.1; // rad/s
  void validate() const;             // throws ParameterError naming the key
  static const ParameterTable<ImmParameters> &parameters();
};

class ImmPredictor final : public Predictor {
public:
  using Cv = Eigen::Matrix<double, 6, 1>;
  using CvCov = Eigen::Matrix<double, 6, 6>;
  using Ct = Eigen::Matrix<double, 7, 1>;
  using CtCov = Eigen::Matrix<double, 7, 7>;

  explicit ImmPredictor(ImmParameters parameters = {});
  int dimension() const override { return 3; }
  Counters counters() const override;
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  const Eigen::MatrixXd *covariance() const override;
  bool forecast(const std::vector<double> &times, Forecast &out) override;

  // Mode probabilities (CV, CT) after the last step.
  const std::array<double, 2> &mode_probabilities() const { return mu_; }
  double turn_rate() const { return ct_[4]; }
  // Each model's estimate after the last step (for tests).
  const Cv &cv_state() const { return cv_; }
  const CvCov &cv_covariance() const { return cv_P_; }
  const Ct &ct_state() const { return ct_; }
  const CtCov &ct_covariance() const { return ct_P_; }

  // The coordinated-turn motion over dt and its Jacobian (for tests).
  static Ct ct_transition(const Ct &x, double dt, CtCov *jacobian);

private:
  void initialise();
  void mix_and_predict(double dt);
  void update(const Eigen::Vector3d &z);
  void predict_cv(Cv &x, CvCov &P, double dt) const;
  void predict_ct(Ct &x, CtCov &P, double dt) const;
  // The position mixture of both models with weights (w_cv, 1 - w_cv).
  static void mixture(const Cv &xv, const CvCov &Pv, const Ct &xc, const CtCov &Pc, double w_cv,
                      Eigen::Ref<Eigen::VectorXd> mean, Eigen::MatrixXd &covariance);

  ImmParameters p_;
  bool initialised_ = false;
  double t_ = 0.0;
  std::vector<std::pair<double, Eigen::Vector3d>> first_;
  Cv cv_ = Cv::Zero();
  CvCov cv_P_ = CvCov::Zero();
  Ct ct_ = Ct::Zero();
  CtCov ct_P_ = CtCov::Zero();
  std::array<double, 2> mu_{0.5, 0.5};
  long updates_ = 0, coasts_ = 0;
  double dt_next_ = 0.0; // t_next - t of the last step
  Eigen::VectorXd prediction_ = Eigen::VectorXd::Zero(3);
  Eigen::MatrixXd covariance_ = Eigen::MatrixXd::Zero(3, 3);
};

} // namespace chaostrack::predictor
