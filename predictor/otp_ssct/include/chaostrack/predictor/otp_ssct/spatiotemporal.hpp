#pragma once
// Room otp_ssct: the paper's method (Algorithm 1) and the window it learns on.
// Significant points and spatiotemporal features of a window (paper Eqs.
// 15-17) and the weights beta of the identification fitness (Eq. 22).
#include "chaostrack/predictor/identification/volterra.hpp"

#include <Eigen/Core>

#include <vector>

namespace chaostrack::predictor {

// Eq. 15, walked from the window's start: the next significant point after i
// is the first j with j - i >= sigma and |x(j) - x(i)| / (|x(j) + x(i)| / 2)
// >= rho. The denominator is floored at `floor` (READING-NOTES: it explodes
// near zero crossings). Returns positions in the window (Eq. 16).
std::vector<int> significant_points(const Eigen::Ref<const Eigen::VectorXd> &window, double rho,
                                    int sigma, double floor);
void significant_points(const Eigen::Ref<const Eigen::VectorXd> &window, double rho, int sigma,
                        double floor, std::vector<int> &points); // reuses `points`

// Eq. 17 with the READING-NOTES reading: a_l = 1 / (1 + exp(-10 l' + 5)) with
// l' = l / (W - 1) the position normalised to [0, 1] (recency); partial(l) =
// (q + 1) a_l / (Q + 1) between the q-th and (q + 1)-th significant point
// (q = 0 before the first), a_l after the last.
void spatiotemporal_features(int length, const std::vector<int> &points,
                             Eigen::Ref<Eigen::VectorXd> out);
// The recency a_l of Eq. 17 for a window of `length`, and the features from
// it (the same values; lets a caller reuse a_l while the length is unchanged).
void recency(int length, Eigen::Ref<Eigen::VectorXd> a);
void spatiotemporal_features(const Eigen::Ref<const Eigen::VectorXd> &a,
                             const std::vector<int> &points, Eigen::Ref<Eigen::VectorXd> out);

// Eq. 22: b_l = sum_{k=1..p} sum_{i=0..m-1} partial(n_l - i tau)^k over the
// samples phase point l uses (n_l its newest sample, a window position), and
// beta_l = b_l / sum b (the sum over the L phase points; M is a misprint).
void spatiotemporal_weights(const VolterraStructure &model,
                            const Eigen::Ref<const Eigen::VectorXd> &features, int first_point,
                            int count, Eigen::Ref<Eigen::VectorXd> beta);

} // namespace chaostrack::predictor
