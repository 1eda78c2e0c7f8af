#include "chaostrack/predictor/otp_ssct/dynamic_split_window.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::predictor {

double dtw_distance(const Eigen::Ref<const Eigen::VectorXd> &a,
                    const Eigen::Ref<const Eigen::VectorXd> &b, std::vector<double> &work) {
  const auto n = a.size(), m = b.size();
  if (n == 0 || m == 0)
    throw std::invalid_argument("DTW of an empty sequence");
  // Two rows of the cumulative cost p(i, j) = (a_i - b_j)^2 + min(three neighbours).
  if (work.size() < static_cast<std::size_t>(2 * (m + 1)))
    work.resize(2 * (m + 1));
  std::fill(work.begin(), work.begin() + 2 * (m + 1), std::numeric_limits<double>::infinity());
  double *prev = work.data(), *cur = work.data() + (m + 1);
  prev[0] = 0.0;
  for (Eigen::Index i = 1; i <= n; ++i) {
    cur[0] = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 1; j <= m; ++j) {
      const double d = a[i - 1] - b[j - 1];
      cur[j] = d * d + std::min({prev[j - 1], prev[j], cur[j - 1]});
    }
    std::swap(prev, cur);
  }
  return std::sqrt(prev[m]);
}

double dtw_distance(const Eigen::Ref<const Eigen::VectorXd> &a,
                    const Eigen::Ref<const Eigen::VectorXd> &b) {
  std::vector<double> work;
  return dtw_distance(a, b, work);
}

double volatility(const Eigen::Ref<const Eigen::VectorXd> &w) {
  const double range = w.maxCoeff() - w.minCoeff();
  if (!(range > 0))
    return 0.0;
  const double mean = w.mean();
  const double var = (w.array() - mean).square().sum() / static_cast<double>(w.size());
  return var / range;
}

void WindowRule::validate() const {
  if (base < 2 || min_length < 2 || max_length < min_length || base < min_length ||
      base > max_length)
    throw std::invalid_argument(
        fmt::format("dynamic window: need 2 <= min_length {} <= base {} <= max_length {}",
                    min_length, base, max_length));
  if (!(delta >= 0 && delta <= 1) || !(epsilon >= 0 && epsilon <= 1))
    throw std::invalid_argument(
        fmt::format("dynamic window: delta {} and epsilon {} must be in [0, 1]", delta, epsilon));
}

int WindowRule::length(double R_V, double R_E) const {
  const double lambda = std::abs(R_V) >= delta ? 1.0 : 0.0; // Eq. 12
  const double mu = std::abs(R_E) >= epsilon ? 1.0 : 0.0;   // Eq. 13
  double dw = (lambda * R_V + mu * R_E) * base / 2.0;       // Eq. 11
  if (!std::isfinite(dw))
    dw = dw > 0 ? max_length : -static_cast<double>(base);
  const double W = std::clamp(std::round(base + dw), static_cast<double>(min_length),
                              static_cast<double>(max_length)); // Eq. 10, clamped
  return static_cast<int>(W);
}

DynamicSplitWindow::DynamicSplitWindow(WindowRule rule, double threshold)
    : rule_(rule), threshold_(threshold), length_(rule.base) {
  rule_.validate();
  if (!std::isfinite(threshold))
    throw std::invalid_argument(fmt::format("TH_dtw must be finite, got {}", threshold));
  work_.reserve(2 * (rule_.max_length + 1));
  old_window_.resize(rule_.max_length);
  old_errors_.resize(rule_.max_length);
  centred_old_.resize(rule_.max_length);
  centred_new_.resize(rule_.max_length);
}

void DynamicSplitWindow::save_old(const Eigen::Ref<const Eigen::VectorXd> &window,
                                  const Eigen::Ref<const Eigen::VectorXd> &errors) {
  old_length_ = static_cast<int>(std::min<Eigen::Index>(window.size(), old_window_.size()));
  old_errors_length_ = static_cast<int>(std::min<Eigen::Index>(errors.size(), old_errors_.size()));
  old_window_.head(old_length_) = window.tail(old_length_);
  old_errors_.head(old_errors_length_) = errors.tail(old_errors_length_);
  const auto w = old_window_.head(old_length_);
  centred_old_.head(old_length_) = w.array() - w.mean();
}

void DynamicSplitWindow::reset(const Eigen::Ref<const Eigen::VectorXd> &first_window,
                               const Eigen::Ref<const Eigen::VectorXd> &first_errors) {
  save_old(first_window, first_errors);
  length_ = static_cast<int>(first_window.size());
  if (threshold_ <= 0) {
    const auto n = first_window.size();
    const double step =
        n > 1 ? (first_window.tail(n - 1) - first_window.head(n - 1)).cwiseAbs().mean() : 0.0;
    threshold_ = 3.0 * std::sqrt(static_cast<double>(rule_.base)) * std::max(step, 1e-12);
  }
}

int DynamicSplitWindow::update(const Eigen::Ref<const Eigen::VectorXd> &latest,
                               const Eigen::Ref<const Eigen::VectorXd> &errors) {
  const int available = static_cast<int>(latest.size());
  const int n = std::min(length_, available);
  const auto sw_new = latest.tail(n);
  const auto old_window = old_window_.head(old_length_);
  if (rule_.centre) {
    auto centred = centred_new_.head(n);
    centred = sw_new.array() - sw_new.mean();
    last_distance_ = dtw_distance(centred, centred_old_.head(old_length_), work_);
  } else {
    last_distance_ = dtw_distance(sw_new, old_window, work_);
  }
  if (last_distance_ > threshold_) {
    const double v_old = volatility(old_window), v_new = volatility(sw_new);
    const double e_old =
        old_errors_length_ ? old_errors_.head(old_errors_length_).cwiseAbs().mean() : 0.0;
    const auto e_tail = errors.tail(std::min<Eigen::Index>(n, errors.size()));
    const double e_new = e_tail.size() ? e_tail.cwiseAbs().mean() : 0.0;
    const double R_V = v_old > 0 ? (v_new - v_old) / v_old : 0.0; // Eq. 6
    const double R_E = e_old > 0 ? (e_new - e_old) / e_old : 0.0; // Eq. 7
    length_ = std::min(rule_.length(R_V, R_E), available);
    // SW_old: the window after this adjustment.
    save_old(latest.tail(length_), errors.tail(std::min<Eigen::Index>(length_, errors.size())));
    ++adjustments_;
  } else {
    length_ = n;
  }
  return length_;
}

} // namespace chaostrack::predictor
