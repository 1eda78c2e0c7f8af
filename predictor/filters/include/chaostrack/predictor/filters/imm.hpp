#pragma once
// Room filters: the reference predictors a tracking engineer uses (persistence, Kalman, IMM).
// An interacting multiple model filter (Blom and Bar-Shalom 1988; Bar-Shalom,
// Li, Kirubarajan, "Estimation with Applications to Tracking and Navigation",
// Sections 11.6-11.7) over models of different state sizes:
//   CV: [x vx y vy z vz] (6), white-noise acceleration on every axis;
//   CT: [x vx y vy omega z vz] (7), the horizontal coordinated turn with an
//       unknown turn rate omega (an EKF), constant velocity in height;
//   CA (`models: cv-ct-ca`): [x vx y vy z vz ax ay az] (9), Wiener-process
//       acceleration on every axis (as ca-kalman).
// Mixing happens in the union of their states, [x vx y vy omega z vz ax ay
// az] (without the accelerations when there is no CA model): a model enters
// it with the components it lacks at 0 and variances initial_turn_rate_sd^2
// and initial_acceleration_sd^2, and leaves it by dropping them. The Markov
// chain stays with p_ii = stay_probability and moves to each other mode with
// (1 - p_ii) / (M - 1). The prediction of the next sample is the
// mode-probability-weighted mean of the models' predictions, its covariance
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
  double cv_process_noise = 1.0;        // acceleration std, m/s^2
  double ct_process_noise = 0.5;        // acceleration std in the turn model, m/s^2
  double turn_rate_noise = 0.05;        // std of the turn-rate change, rad/s per s
  double measurement_noise = 1.0;       // position std, m; > 0
  double stay_probability = 0.95;       // p_ii of the Markov chain, in (0, 1)
  double initial_turn_rate_sd = 0.1;    // rad/s
  bool with_ca = false;                 // models: cv-ct (false) or cv-ct-ca
  double ca_process_noise = 1.0;        // acceleration increment std per step, m/s^2
  double initial_acceleration_sd = 2.0; // m/s^2, of a model without one entering CA
  void validate() const;                // throws ParameterError naming the key
  static const ParameterTable<ImmParameters> &parameters();
};

class ImmPredictor final : public Predictor {
public:
  using Cv = Eigen::Matrix<double, 6, 1>;
  using CvCov = Eigen::Matrix<double, 6, 6>;
  using Ct = Eigen::Matrix<double, 7, 1>;
  using CtCov = Eigen::Matrix<double, 7, 7>;
  enum class Kind { cv, ct, ca };

  explicit ImmPredictor(ImmParameters parameters = {});
  int dimension() const override { return 3; }
  Counters counters() const override;
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  const Eigen::MatrixXd *covariance() const override;
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  // The next update's R (3 x 3, positive definite) instead of
  // measurement_noise^2 I; the initialisation keeps measurement_noise.
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override;
  // Whether set_measurement_covariance would take R (for re-filtering, without a copy).
  static bool accepts_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R);
  bool accepts_raw_reading(const RawReading &) const { return false; }

  // Mode probabilities (CV, CT[, CA]) after the last step.
  const std::vector<double> &mode_probabilities() const { return mu_; }
  std::vector<std::string> component_labels() const override;
  const Eigen::VectorXd *component_weights() const override; // the mode probabilities
  double turn_rate() const { return models_[1].x[4]; }
  // The filtered position: the modes' positions weighted by mu (a tracker's estimate).
  const Eigen::VectorXd *estimate() const override;
  // Each model's estimate after the last step (for tests).
  Cv cv_state() const { return models_[0].x; }
  CvCov cv_covariance() const { return models_[0].P; }
  Ct ct_state() const { return models_[1].x; }
  CtCov ct_covariance() const { return models_[1].P; }
  const Eigen::VectorXd &ca_state() const { return models_.back().x; } // with_ca only
  const Eigen::MatrixXd &ca_covariance() const { return models_.back().P; }

  // The coordinated-turn motion over dt and its Jacobian (for tests).
  static Ct ct_transition(const Ct &x, double dt, CtCov *jacobian);
  // The CA model's transition and process noise over dt (for tests).
  static Eigen::MatrixXd ca_transition(double dt);
  static Eigen::MatrixXd ca_process_covariance(double dt, double sigma);

private:
  struct Model {
    Kind kind;
    Eigen::VectorXd x;
    Eigen::MatrixXd P;
    std::vector<int> in_union;   // union index of each state component
    std::array<int, 3> position; // state indices of x, y, z
  };
  void initialise();
  void mix_and_predict(double dt);
  void update(const Eigen::Vector3d &z);
  void predict(const Model &m, Eigen::VectorXd &x, Eigen::MatrixXd &P, double dt) const;
  // mu after one step of the Markov chain.
  std::vector<double> propagate(const std::vector<double> &mu) const;
  // The position mixture of (x_i, P_i) with weights w (the last one 1 - the others).
  void mixture(const std::vector<Eigen::VectorXd> &x, const std::vector<Eigen::MatrixXd> &P,
               const std::vector<double> &w, Eigen::Ref<Eigen::VectorXd> mean,
               Eigen::MatrixXd &covariance) const;

  ImmParameters p_;
  bool initialised_ = false;
  double t_ = 0.0;
  std::vector<std::pair<double, Eigen::Vector3d>> first_;
  std::vector<Eigen::Matrix3d> first_R_; // their covariances
  std::vector<Model> models_;            // CV, CT[, CA]
  int union_size_ = 7;
  std::vector<double> mu_;
  std::optional<Eigen::Matrix3d> next_R_; // set_measurement_covariance's, for the next step
  long updates_ = 0, coasts_ = 0;
  double dt_next_ = 0.0; // t_next - t of the last step
  Eigen::VectorXd prediction_ = Eigen::VectorXd::Zero(3);
  Eigen::MatrixXd covariance_ = Eigen::MatrixXd::Zero(3, 3);
  mutable Eigen::VectorXd weights_; // filled when asked for
  mutable Eigen::VectorXd estimate_ = Eigen::VectorXd::Zero(3);
};

} // namespace chaostrack::predictor
