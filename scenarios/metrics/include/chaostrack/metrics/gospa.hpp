#pragma once
// The metrics room: the generalized optimal sub-pattern assignment metric
// (GOSPA; Rahmathullah, Garcia-Fernandez and Svensson 2017, "Generalized
// optimal sub-pattern assignment metric", FUSION) between a set of truths
// and a set of estimates (tracks), and OSPA (Schuhmacher, Vo and Vo 2008)
// beside it. For |X| <= |Y| (swap them otherwise),
//   d(X, Y)^p = min over assignments pi of sum_i min(|x_i - y_pi(i)|, c)^p
//               + (c^p / alpha) (|Y| - |X|),
// Eq. (1) of the paper. With alpha = 2 it splits into its parts (Eq. (3)):
// the localisation error of the pairs closer than c, and c^p / 2 for each
// missed truth and each false estimate.
#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace chaostrack::metrics {

struct GospaParameters {
  double c = 50;    // cut-off distance, m; > 0
  double p = 2;     // order; >= 1
  double alpha = 2; // in (0, 2]; 2 splits the metric into its parts
  // Throws std::invalid_argument naming the offending value.
  void validate() const;
};

struct Gospa {
  double distance = 0; // d(X, Y), m
  // The parts of distance^p (alpha = 2 only; else all 0 but `localisation`,
  // the assigned pairs' capped sum): localisation + missed + false = d^p.
  double localisation = 0; // sum of |x - y|^p over the pairs closer than c
  double missed = 0;       // c^p / 2 per truth left without an estimate
  double false_ = 0;       // c^p / 2 per estimate left without a truth
  std::size_t missed_count = 0, false_count = 0;
  // assigned[i]: the estimate truth i is assigned to (closer than c), or -1.
  std::vector<long> assigned;
};

// Rows of `truths` and `estimates` are points of the same dimension. The
// assignment is optimal to within (rows + cols) c^p 2^-40 of d^p: dlib's
// Hungarian algorithm (max_cost_assignment) needs integer costs, so the
// capped costs are scaled by 2^40 / c^p and rounded; the reported values are
// computed from the exact distances of the assignment found. Throws
// std::invalid_argument for dimensions that differ or non-finite points.
Gospa gospa(const Eigen::MatrixXd &truths, const Eigen::MatrixXd &estimates,
            const GospaParameters &parameters = {});

// OSPA (Schuhmacher et al. 2008, Eq. (3)): the same cut-off and order,
// normalised by the larger cardinality; 0 for two empty sets, c where one is.
double ospa(const Eigen::MatrixXd &truths, const Eigen::MatrixXd &estimates, double c, double p);

} // namespace chaostrack::metrics
