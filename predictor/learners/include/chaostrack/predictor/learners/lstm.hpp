#pragma once
// Room learners: experiment 3's machine-learning baselines on OTP-SSCT's window.
// The LSTM baseline of experiment 3 (after Shi et al., IJCNN 2018, ref. [14]):
// one LSTM layer of `hidden` cells reads the delay vector X(n) as a sequence
// of m scalars, oldest first, and a linear read-out of the last hidden state
// gives the target. Trained on the window at every step by full-batch Adam on
// the mean squared error, warm-started from the previous step's weights
// (initial_epochs the first time, epochs after), seeded.
// Written here: none of the project's libraries (dlib included) has a
// recurrent layer, and a one-layer LSTM with backpropagation through time is
// small; the gradient is tested against finite differences.
#include "chaostrack/predictor/identification/initial_population.hpp"
#include "chaostrack/predictor/learners/windowed_regression.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace chaostrack::predictor {

struct LstmOptions {
  int hidden = 8;
  int initial_epochs = 300, epochs = 30;
  double learning_rate = 0.01; // Adam, beta1 0.9, beta2 0.999
  std::uint64_t seed = 1;
  void validate() const;                                  // throws ParameterError naming the key
  static const ParameterTable<LstmOptions> &parameters(); // all but the seed
};

class Lstm final : public WindowRegressor {
public:
  explicit Lstm(LstmOptions options = {});
  void fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
           const Eigen::Ref<const Eigen::VectorXd> &y) override;
  double predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) override;

  // All weights in one vector (input, recurrent and bias weights of the four
  // gates i, f, g, o, then the read-out), and the loss 1/(2L) sum (f - y)^2
  // with its gradient, for the tests.
  const Eigen::VectorXd &parameters() const { return theta_; }
  void set_parameters(const Eigen::VectorXd &theta);
  double loss(const Eigen::Ref<const Eigen::MatrixXd> &X,
              const Eigen::Ref<const Eigen::VectorXd> &y, Eigen::VectorXd *gradient);

private:
  double forward(const Eigen::Ref<const Eigen::RowVectorXd> &x);
  LstmOptions o_;
  Rng rng_;
  Eigen::VectorXd theta_, m1_, m2_, gradient_;
  long adam_steps_ = 0;
  bool trained_ = false;
  // Per time step of the last forward pass: gates and states (columns).
  Eigen::MatrixXd gates_, cells_, hiddens_;
};

} // namespace chaostrack::predictor
