#pragma once
// Room identification: the Volterra model and the searches that identify its kernels.
// The p-order discrete Volterra model with memory m and delay tau (paper
// Eqs. 3, 4, 37): the prediction is a linear combination of the monomials
// x(n - i1 tau) ... x(n - ik tau), i1 <= ... <= ik, k = 1..p, plus an optional
// constant h0 (Eq. 14 sums from k = 0; Table 1 has none). Kernels are named as
// the paper names them: h1(0), h2(0,1), h3(1,2,2).
#include <Eigen/Core>

#include <string>
#include <vector>

namespace chaostrack::predictor {

class VolterraStructure {
public:
  // The most kernels a model has: each is a column of every window's features.
  static constexpr double kMaxKernels = 10000;
  // D of memory m and order p, C(m + p, p) - 1 [+ 1], in floating point (no overflow).
  static double count_kernels(int memory, int order, bool constant);
  // Throws std::invalid_argument for m < 1, tau < 1, p < 1 or D > kMaxKernels
  // (naming the value).
  VolterraStructure(int memory, int delay, int order, bool constant = false);

  int memory() const { return m_; }
  int delay() const { return tau_; }
  int order() const { return p_; }
  bool constant() const { return constant_; }
  // D = [constant] + sum_{k=1..p} C(k + m - 1, k).
  int kernel_count() const { return static_cast<int>(monomials_.size()) + (constant_ ? 1 : 0); }
  // Lags (i1 <= ... <= ik) of each non-constant kernel, in the paper's order.
  const std::vector<std::vector<int>> &monomials() const { return monomials_; }
  std::vector<std::string> kernel_names() const;
  // The earliest sample a phase point at n reaches back: n - (m - 1) tau.
  int span() const { return (m_ - 1) * tau_; }

  // Features of the phase point ending at sample n of `x`:
  // row = [1?, prod_j x(n - i_j tau) for each monomial]. Needs n >= span().
  void features(const Eigen::Ref<const Eigen::VectorXd> &x, int n,
                Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> row) const;
  // One row per phase point n = first..last (inclusive), built once per window.
  Eigen::MatrixXd feature_matrix(const Eigen::Ref<const Eigen::VectorXd> &x, int first,
                                 int last) const;
  void feature_matrix(const Eigen::Ref<const Eigen::VectorXd> &x, int first, int last,
                      Eigen::MatrixXd &out) const; // reuses out's storage

private:
  int m_, tau_, p_;
  bool constant_;
  std::vector<std::vector<int>> monomials_;
  // Monomial k = monomial parent_[k] (or 1 if -1) times lag last_lag_[k].
  std::vector<int> parent_, last_lag_;
};

} // namespace chaostrack::predictor
