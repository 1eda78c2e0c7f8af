#pragma once
// Room learners: experiment 3's machine-learning baselines on OTP-SSCT's window.
// The kernel machines of experiment 3, each a WindowRegressor with the
// Gaussian kernel k(a, b) = exp(-|a - b|^2 / (2 s^2)). Width s: given, or
// (0) the median distance between the window's phase points (the median
// heuristic), so it follows the data's scale. Dictionaries are capped.
#include "chaostrack/predictor/learners/windowed_regression.hpp"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace chaostrack::predictor {

// The median of the pairwise Euclidean distances of the rows; 1 if all coincide.
double median_distance(const Eigen::Ref<const Eigen::MatrixXd> &X);

// KLMS (Liu, Pokharel and Principe, IEEE Trans. Signal Process. 56:543,
// 2008), written here (no Debian library has it): f = sum_j a_j k(c_j, .),
// each sample in time order updates f by eta e k(x, .). Sparsified by the
// novelty criterion (Platt 1991): x becomes a new centre only if it is
// farther than novelty_distance x s from every centre and |e| exceeds
// novelty_error; otherwise (and once the dictionary is full) its update goes
// to the nearest centre's coefficient (Chen et al.'s quantised KLMS, IEEE
// TNNLS 23:22, 2012), so nothing is thrown away. Refit from zero on the
// window at every step, `passes` sweeps over it.
struct KlmsOptions {
  double step_size = 0.5;        // eta, in (0, 2) for the normalised kernel
  double kernel_width = 0.0;     // s; 0 = median heuristic
  double novelty_distance = 0.1; // delta_1 / s
  double novelty_error = 1e-3;   // delta_2 (standardised targets)
  int max_dictionary = 100;
  int passes = 5;
  void validate() const; // throws ParameterError naming the key
  static const ParameterTable<KlmsOptions> &parameters();
};

class Klms final : public WindowRegressor {
public:
  explicit Klms(KlmsOptions options = {});
  void fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
           const Eigen::Ref<const Eigen::VectorXd> &y) override;
  double predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) override;
  std::vector<std::pair<std::string, double>> counters() const override {
    return {{"dictionary", static_cast<double>(size_)}};
  }
  int dictionary_size() const { return size_; }

private:
  double evaluate(const Eigen::Ref<const Eigen::RowVectorXd> &x, int *nearest,
                  double *distance2) const;
  KlmsOptions o_;
  double gamma_ = 0.5; // 1 / (2 s^2)
  Eigen::MatrixXd centres_;
  Eigen::VectorXd coefficients_;
  int size_ = 0;
};

// KRLS with Engel's approximate linear dependence (Engel, Mannor and Meir,
// IEEE Trans. Signal Process. 52:2275, 2004): dlib::krls. Refit from an empty
// dictionary on the window at every step; ALD tolerance nu; at most
// max_dictionary centres (dlib then drops the oldest). dlib works with the
// kernel k + 0.01 (its constant tau: an implicit bias term).
struct KrlsOptions {
  double kernel_width = 0.0; // s; 0 = median heuristic
  double tolerance = 1e-3;   // nu
  int max_dictionary = 100;
  void validate() const;
  static const ParameterTable<KrlsOptions> &parameters();
};

class Krls final : public WindowRegressor {
public:
  explicit Krls(KrlsOptions options = {});
  ~Krls() override;
  void fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
           const Eigen::Ref<const Eigen::VectorXd> &y) override;
  double predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) override;
  std::vector<std::pair<std::string, double>> counters() const override;
  // The fitted f as a dictionary and coefficients, for tests and reports.
  Eigen::MatrixXd dictionary() const;
  Eigen::VectorXd coefficients() const;
  double gamma() const { return gamma_; }

private:
  struct Impl;
  KrlsOptions o_;
  double gamma_ = 0.5;
  std::unique_ptr<Impl> impl_;
};

// epsilon-SVR with the Gaussian kernel: libsvm (Chang and Lin), retrained on
// the window at every step (its dictionary, the support vectors, is at most
// the window). C and epsilon act on standardised targets.
struct SvrOptions {
  double kernel_width = 0.0; // s; 0 = median heuristic
  double C = 10.0;
  double epsilon = 0.01;
  double tolerance = 1e-4; // libsvm's stopping tolerance
  void validate() const;
  static const ParameterTable<SvrOptions> &parameters();
};

class EpsilonSvr final : public WindowRegressor {
public:
  explicit EpsilonSvr(SvrOptions options = {});
  ~EpsilonSvr() override;
  void fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
           const Eigen::Ref<const Eigen::VectorXd> &y) override;
  double predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) override;
  std::vector<std::pair<std::string, double>> counters() const override {
    return {{"support_vectors", static_cast<double>(support_vectors())}};
  }
  int support_vectors() const;

private:
  struct Impl;
  SvrOptions o_;
  std::unique_ptr<Impl> impl_;
};

} // namespace chaostrack::predictor
