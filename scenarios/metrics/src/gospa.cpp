#include "chaostrack/metrics/gospa.hpp"

#include <dlib/optimization/max_cost_assignment.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::metrics {
namespace {

constexpr double kScale = 1099511627776.0; // 2^40

void check_points(const Eigen::MatrixXd &a, const Eigen::MatrixXd &b) {
  if (a.rows() > 0 && b.rows() > 0 && a.cols() != b.cols())
    throw std::invalid_argument(
        fmt::format("GOSPA: truths of {} axes against estimates of {}", a.cols(), b.cols()));
  if (!a.allFinite() || !b.allFinite())
    throw std::invalid_argument("GOSPA: a truth or an estimate is not finite");
}

// The assignment of each row of `small` (|small| <= |large|) to a row of
// `large` minimising the sum of min(d, c)^p, by dlib's Hungarian algorithm on
// a square matrix: rows past |small| are free (cost 0 to every column).
std::vector<long> assign(const Eigen::MatrixXd &small, const Eigen::MatrixXd &large, double c,
                         double p) {
  const long n = small.rows(), m = large.rows();
  const double cp = std::pow(c, p);
  dlib::matrix<long> gain(m, m);
  for (long i = 0; i < m; ++i)
    for (long j = 0; j < m; ++j) {
      double cost = 0;
      if (i < n) {
        const double d = std::min((small.row(i) - large.row(j)).norm(), c);
        cost = std::pow(d, p) / cp; // in [0, 1]
      }
      gain(i, j) = static_cast<long>(std::llround(kScale * (1 - cost))); // maximised
    }
  auto a = dlib::max_cost_assignment(gain);
  a.resize(static_cast<std::size_t>(n));
  return a;
}

} // namespace

void GospaParameters::validate() const {
  if (!(c > 0) || !std::isfinite(c))
    throw std::invalid_argument(fmt::format("GOSPA: c must be > 0, got {}", c));
  if (!(p >= 1) || !std::isfinite(p))
    throw std::invalid_argument(fmt::format("GOSPA: p must be >= 1, got {}", p));
  if (!(alpha > 0 && alpha <= 2))
    throw std::invalid_argument(fmt::format("GOSPA: alpha must be in (0, 2], got {}", alpha));
}

Gospa gospa(const Eigen::MatrixXd &truths, const Eigen::MatrixXd &estimates,
            const GospaParameters &g) {
  g.validate();
  check_points(truths, estimates);
  const long n = truths.rows(), m = estimates.rows();
  const double cp = std::pow(g.c, g.p);
  Gospa out;
  out.assigned.assign(static_cast<std::size_t>(n), -1);
  const bool truths_smaller = n <= m;
  const auto pairs =
      truths_smaller ? assign(truths, estimates, g.c, g.p) : assign(estimates, truths, g.c, g.p);
  double capped = 0; // sum of min(d, c)^p over the assignment
  std::size_t close = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const long i = truths_smaller ? static_cast<long>(k) : pairs[k];
    const long j = truths_smaller ? pairs[k] : static_cast<long>(k);
    const double d = (truths.row(i) - estimates.row(j)).norm();
    capped += std::pow(std::min(d, g.c), g.p);
    if (d < g.c) {
      out.assigned[static_cast<std::size_t>(i)] = j;
      out.localisation += std::pow(d, g.p);
      ++close;
    }
  }
  const double unmatched = static_cast<double>(std::max(n, m) - std::min(n, m));
  out.distance = std::pow(capped + cp / g.alpha * unmatched, 1 / g.p);
  if (g.alpha == 2) { // the parts (Eq. (3)): a pair at c or beyond is a miss and a false track
    out.missed_count = static_cast<std::size_t>(n) - close;
    out.false_count = static_cast<std::size_t>(m) - close;
    out.missed = cp / 2 * static_cast<double>(out.missed_count);
    out.false_ = cp / 2 * static_cast<double>(out.false_count);
  } else {
    out.localisation = capped;
  }
  return out;
}

double ospa(const Eigen::MatrixXd &truths, const Eigen::MatrixXd &estimates, double c, double p) {
  GospaParameters g{c, p, 1};
  g.validate();
  const long larger = std::max(truths.rows(), estimates.rows());
  if (larger == 0)
    return 0;
  // OSPA^p = (min sum of capped d^p + c^p (|Y| - |X|)) / max(|X|, |Y|): GOSPA with alpha 1.
  const double d = gospa(truths, estimates, g).distance;
  return std::pow(std::pow(d, p) / static_cast<double>(larger), 1 / p);
}

} // namespace chaostrack::metrics
