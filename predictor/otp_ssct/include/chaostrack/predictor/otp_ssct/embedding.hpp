#pragma once
// Room otp_ssct: the paper's method (Algorithm 1) and the window it learns on.
// Delay and embedding dimension from the history (the paper says only that
// they are "determined by the historical trajectory"): tau at the first local
// minimum of the average mutual information (Fraser and Swinney 1986), m by
// Cao's E1 saturation (Cao 1997).
#include <Eigen/Core>

#include <vector>

namespace chaostrack::predictor {

// I(lag) for lag = 0..max_lag with an equal-width histogram of `bins` bins.
std::vector<double> average_mutual_information(const Eigen::Ref<const Eigen::VectorXd> &x,
                                               int max_lag, int bins = 16);
// The first lag >= 1 where I(lag) < I(lag - 1) and I(lag) <= I(lag + 1); if
// I keeps falling, the first lag where it drops below I(0) / e; else max_lag.
int select_delay(const Eigen::Ref<const Eigen::VectorXd> &x, int max_lag, int bins = 16);

struct CaoResult {
  std::vector<double> E1, E2; // index d - 1 for d = 1..max_dimension
};
// Cao's E1(d) = E(d + 1) / E(d) and E2(d) = E*(d + 1) / E*(d), nearest
// neighbours in the maximum norm.
CaoResult cao(const Eigen::Ref<const Eigen::VectorXd> &x, int tau, int max_dimension);
// The smallest d with E1(d) >= threshold (E1 has saturated), or max_dimension.
int select_dimension(const Eigen::Ref<const Eigen::VectorXd> &x, int tau, int max_dimension,
                     double threshold = 0.9);

} // namespace chaostrack::predictor
