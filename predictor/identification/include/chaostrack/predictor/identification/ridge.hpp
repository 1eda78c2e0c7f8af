#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// Weighted ridge regression with the ridge chosen in closed form per fit:
//   minimise sum_l w_l (y_l - X_l h)^2 + lambda ||h||^2.
// One eigendecomposition of the D x D Gram matrix G = X^T W X = V diag(s) V^T
// gives, for every lambda, the coefficients h = V diag(1 / (s + lambda)) V^T X^T W y,
// the trace of the hat matrix tr H = sum s / (s + lambda) and the residual
// sum of squares in O(D) (Golub, Heath and Wahba 1979), so the ridge is
// picked from a log grid at little cost:
//  - gcv: GCV(lambda) = (RSS / n) / (1 - tr H / n)^2 (Golub et al. Eq. 1.4);
//  - loo: exact leave-one-out, mean of w_l (e_l / (1 - H_ll))^2, O(n D) per lambda;
//  - fixed: the given lambda.
// The fit also reports the AICc of Hurvich, Simonoff and Tsai (1998, Eq. 6)
// with tr H as the degrees of freedom, log(RSS / n) + 1 + 2 (tr H + 1) /
// (n - tr H - 2), for choosing between models (order, memory). Weights are
// rescaled to mean 1, so n is the number of rows.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <string>

namespace chaostrack::predictor {

enum class RidgeCriterion { fixed, gcv, loo };
RidgeCriterion parse_ridge_criterion(const std::string &name); // throws std::invalid_argument
std::string to_string(RidgeCriterion criterion);

// Horizons beyond the next sample (`forecast:`): a ridge of their own on the
// same features, fitted per horizon (direct), or the one-step map iterated on
// its own predictions.
enum class MultiHorizonFit { direct, iterated };
MultiHorizonFit parse_multi_horizon_fit(const std::string &name); // throws std::invalid_argument
std::string to_string(MultiHorizonFit fit);
inline constexpr const char *kMultiHorizonFitDoc =
    "horizons > 1: a ridge of their own on the same features (direct), or the map iterated on "
    "its own predictions";

struct RidgeFit {
  Eigen::VectorXd coefficients;
  double lambda = 0.0; // the ridge chosen (absolute, in the units of G)
  double rss = 0.0;    // weighted residual sum of squares (weights of mean 1)
  double dof = 0.0;    // tr H
  double score = 0.0;  // the criterion at lambda: GCV, the LOO mean square, or RSS / n (fixed)
  double aicc = 0.0;   // +inf where n - tr H - 2 <= 0
};

class RidgeRegression {
public:
  // Grid for gcv and loo: lambda = mean(s) 10^k, k from min_exponent to
  // max_exponent in steps of 1/4. `fixed_lambda` is used as given (absolute)
  // for fixed. Throws std::invalid_argument naming a bad value.
  explicit RidgeRegression(RidgeCriterion criterion = RidgeCriterion::gcv,
                           double fixed_lambda = 0.0, double min_exponent = -10.0,
                           double max_exponent = 4.0);
  // X: n x D, y: n, weights: empty or n non-negative values (not all zero).
  // Reuses its storage between calls. Throws std::invalid_argument for
  // mismatched sizes or no rows.
  void fit(const Eigen::Ref<const Eigen::MatrixXd> &X, const Eigen::Ref<const Eigen::VectorXd> &y,
           const Eigen::Ref<const Eigen::VectorXd> &weights, RidgeFit &out);
  // Another target on the last fit's features and weights: the same
  // eigendecomposition, the ridge chosen for this target by the criterion
  // (the direct fits of several horizons: one factorisation, a solve each).
  // Throws std::invalid_argument unless y has the last fit's row count.
  void solve(const Eigen::Ref<const Eigen::VectorXd> &y, RidgeFit &out);

  RidgeCriterion criterion() const { return criterion_; }

private:
  double loo_score(double lambda) const;

  RidgeCriterion criterion_;
  double fixed_lambda_, min_exponent_, max_exponent_;
  Eigen::MatrixXd Xw_, G_, Z_; // sqrt(w) X, its Gram matrix, Xw V
  Eigen::VectorXd yw_, b_, s_, d_, fitted_, sqrt_w_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen_;
  double yy_ = 0.0, mean_s_ = 0.0;
};

} // namespace chaostrack::predictor
