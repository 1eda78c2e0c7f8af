#pragma once
// Online aggregation of experts with second-order regret bounds, as the R
// package opera implements them (Gaillard and Goude), fed the
// instantaneous regrets r_k = l(aggregate) - l(expert k). With the gradient
// trick (opera's loss.gradient = TRUE) the loss is linearised at the
// aggregate, r_k = g . (aggregate - x_k) with g the loss's gradient there, so
// the bound holds against the best convex combination of the experts, which
// can beat every one of them.
// - BOA, Bernstein online aggregation (Wintenberger 2017, "Optimal learning
//   with Bernstein online aggregation", Machine Learning 106): a learning rate
//   per expert, eta_k^-2 = 2.2 sum r_k^2, and the regularised regret
//   sum (r_k - r_k^2 eta_k) in an exponential weight, w_k ~ eta_k exp(eta_k R_k).
// - ML-Poly (Gaillard, Stoltz and van Erven 2014, "A second-order bound with
//   excess losses", COLT): w_k ~ eta_k max(R_k, 0), with
//   eta_k^-1 = eta_k^-1 + r_k^2 + (the growth of B = max r^2); uniform while
//   no expert has positive regret.
// An expert that is asleep (no prediction) takes r_k = 0 and its weight is
// left out of the aggregate (opera's `awake`).
#include <cstddef>
#include <vector>

namespace chaostrack::predictor {

class OnlineAggregation {
public:
  virtual ~OnlineAggregation() = default;
  // The weights of every expert (a uniform prior until it has regret).
  virtual const std::vector<double> &weights() const = 0;
  // After an outcome: each expert's instantaneous regret (0 if asleep).
  virtual void update(const std::vector<double> &regret) = 0;
};

class BernsteinAggregation final : public OnlineAggregation {
public:
  explicit BernsteinAggregation(std::size_t experts);
  const std::vector<double> &weights() const override { return weights_; }
  void update(const std::vector<double> &regret) override;

private:
  std::vector<double> weights_, eta_inv2_, regularised_regret_, log_w_;
};

class PolynomialAggregation final : public OnlineAggregation {
public:
  explicit PolynomialAggregation(std::size_t experts);
  const std::vector<double> &weights() const override { return weights_; }
  void update(const std::vector<double> &regret) override;

private:
  std::vector<double> weights_, eta_, regret_;
  double largest_ = 0; // B, the largest r^2 so far
};

} // namespace chaostrack::predictor
