#include "chaostrack/predictor/identification/volterra.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <stdexcept>

namespace chaostrack::predictor {

double VolterraStructure::count_kernels(int memory, int order, bool constant) {
  double c = 1.0; // C(m + p, p), built as prod_{k=1..p} (m + k) / k
  for (int k = 1; k <= order; ++k)
    c = c * (memory + k) / k;
  return std::round(c) - 1.0 + (constant ? 1.0 : 0.0);
}

VolterraStructure::VolterraStructure(int memory, int delay, int order, bool constant)
    : m_(memory), tau_(delay), p_(order), constant_(constant) {
  if (memory < 1)
    throw std::invalid_argument(fmt::format("Volterra memory m must be >= 1, got {}", memory));
  if (delay < 1)
    throw std::invalid_argument(fmt::format("Volterra delay tau must be >= 1, got {}", delay));
  if (order < 1)
    throw std::invalid_argument(fmt::format("Volterra order p must be >= 1, got {}", order));
  if (count_kernels(memory, order, constant) > kMaxKernels)
    throw std::invalid_argument(
        fmt::format("Volterra order {} with memory {} has {} kernels, more than {}", order, memory,
                    count_kernels(memory, order, constant), kMaxKernels));
  // Order by order, tuples in lexicographic order: h1(0..m-1), h2(0,0), h2(0,1), ...
  std::map<std::vector<int>, int> index;
  std::vector<std::vector<int>> previous = {{}};
  for (int k = 1; k <= p_; ++k) {
    std::vector<std::vector<int>> current;
    for (const auto &prefix : previous)
      for (int i = prefix.empty() ? 0 : prefix.back(); i < m_; ++i) {
        auto tuple = prefix;
        tuple.push_back(i);
        current.push_back(tuple);
      }
    for (const auto &tuple : current) {
      const std::vector<int> prefix(tuple.begin(), tuple.end() - 1);
      parent_.push_back(prefix.empty() ? -1 : index.at(prefix));
      last_lag_.push_back(tuple.back());
      index[tuple] = static_cast<int>(monomials_.size());
      monomials_.push_back(tuple);
    }
    previous = current;
  }
}

std::vector<std::string> VolterraStructure::kernel_names() const {
  std::vector<std::string> names;
  if (constant_)
    names.push_back("h0");
  for (const auto &tuple : monomials_) {
    std::string lags;
    for (int i : tuple)
      lags += (lags.empty() ? "" : ",") + std::to_string(i);
    names.push_back(fmt::format("h{}({})", tuple.size(), lags));
  }
  return names;
}

void VolterraStructure::features(
    const Eigen::Ref<const Eigen::VectorXd> &x, int n,
    Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> row) const {
  const int offset = constant_ ? 1 : 0;
  if (constant_)
    row[0] = 1.0;
  for (std::size_t k = 0; k < monomials_.size(); ++k) {
    const double lagged = x[n - last_lag_[k] * tau_];
    row[offset + k] = parent_[k] < 0 ? lagged : row[offset + parent_[k]] * lagged;
  }
}

void VolterraStructure::feature_matrix(const Eigen::Ref<const Eigen::VectorXd> &x, int first,
                                       int last, Eigen::MatrixXd &out) const {
  if (first < span() || last >= x.size() || last < first)
    throw std::invalid_argument(
        fmt::format("phase points {}..{} need samples {}..{} of a series of {}", first, last,
                    first - span(), last, x.size()));
  out.resize(last - first + 1, kernel_count());
  for (int n = first; n <= last; ++n)
    features(x, n, out.row(n - first));
}

Eigen::MatrixXd VolterraStructure::feature_matrix(const Eigen::Ref<const Eigen::VectorXd> &x,
                                                  int first, int last) const {
  Eigen::MatrixXd out;
  feature_matrix(x, first, last, out);
  return out;
}

} // namespace chaostrack::predictor
