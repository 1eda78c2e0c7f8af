#pragma once
// Room ensemble: predictors made of predictors.
// An online expert mixture: the weighted mean of its members' predictions,
// kept per horizon, with one of three weighting rules.
//
// `rule: boa` (default) and `rule: ml-poly`: Bernstein online aggregation
// (Wintenberger 2017) or ML-Poly (Gaillard, Stoltz and van Erven 2014), as
// opera implements them (online_aggregation.hpp), on the squared error
// |p - z|^2 with the gradient trick: member i's instantaneous regret is
//   r_i = 2 (p - z) . (p - p_i),  p the mixture's own prediction,
// so the second-order bound holds against the best fixed convex combination
// of the members, which can be better than every member; there is no
// learning rate to choose.
//
// `rule: fixed-share`: the exponentially weighted average forecaster with
// Fixed-Share (Herbster and Warmuth 1998, "Tracking the best expert"):
// after each measurement z,
//   w_i <- w_i exp(-eta |p_i - z|^2) / sum, then w_i <- (1 - alpha) w_i + alpha / N,
// so that a member that was bad before a maneuver can take over after it.
// Weights are kept per horizon (h samples ahead: the one-step prediction is
// h = 1), each updated when the sample its predictions were for arrives; a
// missing sample updates nothing. A member with no prediction for a sample
// (warming up, or no forecast) is a sleeping expert (Freund et al. 1997): it
// is left out of that mean and suffers the mixture's own loss, so its weight
// relative to the total stays.
//
// eta. Squared loss |p - z|^2 with |p - z| <= B is exp-concave for
// eta <= 1 / (2 B^2) (Cesa-Bianchi and Lugosi 2006, Sec. 3.3), and with that
// eta the forecaster inherits Fixed-Share's bound: over T samples, against
// any sequence of members with k switches,
//   L_mixture <= L_sequence + ((k + 1) ln N + (T - 1) H(k / (T - 1))) / eta
// for alpha = k / (T - 1) (H the binary entropy). B is the largest member
// error seen so far at that horizon. `eta: bound` uses that eta;
// `eta: calibrated` (default) runs forecasters with eta = 4^j / (2 B^2),
// j = 0..8, each with share alpha, alpha / 10, alpha / 100 and 0
// (calibrate_share), and predicts with the one whose own predictions have
// the least squared error, discounted over `calibration_memory` samples: the
// bound then holds for each of them but not for the pick (a
// follow-the-leader over eta and alpha).
#include "chaostrack/predictor/online_aggregation.hpp"
#include "chaostrack/predictor/predictor.hpp"

#include <Eigen/Core>

#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace chaostrack::predictor {

struct MixtureOptions {
  enum class Rule { boa, ml_poly, fixed_share };
  Rule rule = Rule::boa;
  // Fixed-Share only, from here on.
  double share = 0.01; // alpha, in [0, 1)
  bool calibrated = true;
  // Calibrated: each eta's squared error is discounted by 1 - 1 / memory per
  // sample (0: not discounted), so the pick can change back after a spike.
  double calibration_memory = 50;
  // Calibrated: each eta also runs with share alpha / 10, alpha / 100 and 0,
  // so that a member far better than the rest is not diluted by alpha / N.
  bool calibrate_share = true;
  int eta_steps = 8;     // calibrated: eta = 4^j / (2 B^2), j = 0..eta_steps
  void validate() const; // throws ParameterError naming the key
};

class MixturePredictor final : public Predictor {
public:
  // Throws std::invalid_argument without members or with members of another dimension.
  MixturePredictor(std::vector<std::unique_ptr<Predictor>> members, std::vector<std::string> labels,
                   MixtureOptions options);
  void prepare(const RunInfo &info) override;
  std::vector<std::string> warnings() const override;
  int dimension() const override { return dimension_; }
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  const Eigen::MatrixXd *covariance() const override;
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  // To every member (each as it handles one); taken if any member takes it.
  // The weights learn from it as from a sample there at its step: the
  // predictions made for its time wait up to the run's late_samples.
  bool insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) override;
  bool set_measurement_covariance(const Eigen::Ref<const Eigen::MatrixXd> &R) override;
  // weight_<label> (one-step, last), eta_index (of the calibrated pick),
  // and each member's own counters as <label>.<counter>.
  Counters counters() const override;

  // The one-step weights in force (of the forecaster in use).
  Eigen::VectorXd weights() const { return weights_at(1); }
  std::vector<std::string> component_labels() const override { return labels_; }
  const Eigen::VectorXd *component_weights() const override;

private:
  // The forecasters of one horizon: one weight vector per eta candidate.
  struct Horizon {
    Eigen::MatrixXd w;                              // fixed-share: members x candidates
    Eigen::VectorXd loss;                           // each candidate's own squared error so far
    double largest_error = 0;                       // B^2 so far
    std::unique_ptr<OnlineAggregation> aggregation; // boa, ml-poly
  };
  struct Pending { // predictions waiting for the sample they were for
    double time;
    int horizon;
    Eigen::MatrixXd predictions; // dimension x members
    std::vector<char> has;       // per member
    Eigen::MatrixXd mixed;       // dimension x candidates
  };
  Horizon &horizon(int h);
  int best_candidate(const Horizon &h) const;
  Eigen::VectorXd weights_at(int h) const;
  // Mixes predictions (dimension x members, `has` per member) with h's
  // forecasters; fills pending.mixed and returns the one in use.
  Eigen::VectorXd mix(int h, const Eigen::MatrixXd &predictions, const std::vector<char> &has,
                      Pending &pending);
  // Learns from the sample z at `time` (the step's, or a late one's).
  void score(double time, const Eigen::VectorXd &z);
  std::vector<double> regret_; // boa, ml-poly: one outcome's, per member
  Eigen::VectorXd gradient_;   // boa, ml-poly: 2 (p - z), the squared error's

  std::vector<std::unique_ptr<Predictor>> members_;
  std::vector<std::string> labels_;
  MixtureOptions o_;
  int dimension_;
  struct Candidate {
    double eta;   // multiplier of 1 / (2 B^2)
    double share; // alpha
  };
  std::vector<Candidate> candidates_;
  std::map<int, Horizon> horizons_;
  std::deque<Pending> pending_;
  Eigen::VectorXd prediction_;
  Eigen::MatrixXd covariance_;
  mutable Eigen::VectorXd weights_; // filled when asked for
  bool has_covariance_ = false;
  double t_ = 0, t_next_ = 0, tolerance_ = 0, forget_ = 1;
  int late_samples_ = 0;
};

} // namespace chaostrack::predictor
