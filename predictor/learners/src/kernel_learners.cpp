#include "chaostrack/predictor/learners/kernel_learners.hpp"

#include <dlib/svm/kernel.h>
#include <dlib/svm/krls.h>
#include <fmt/format.h>
#include <libsvm/svm.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace chaostrack::predictor {
namespace {

double gamma_for(double width, const Eigen::Ref<const Eigen::MatrixXd> &X) {
  const double s = width > 0 ? width : median_distance(X);
  return 1.0 / (2 * s * s);
}

} // namespace

double median_distance(const Eigen::Ref<const Eigen::MatrixXd> &X) {
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(X.rows() * (X.rows() - 1) / 2));
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = i + 1; j < X.rows(); ++j)
      d.push_back((X.row(i) - X.row(j)).norm());
  if (d.empty())
    return 1.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double m = d[d.size() / 2];
  return m > 0 ? m : 1.0;
}

// ---- KLMS ----

const ParameterTable<KlmsOptions> &KlmsOptions::parameters() {
  using K = KlmsOptions;
  static const auto table =
      ParameterTable<K>()
          .add(
              "step_size", [](K &k) -> double & { return k.step_size; }, Range::open(0, 2), "",
              "eta, the learning rate")
          .add(
              "kernel_width", [](K &k) -> double & { return k.kernel_width; }, Range::at_least(0),
              "", "Gaussian width s; 0 = the median distance of the window's phase points")
          .add(
              "novelty_distance", [](K &k) -> double & { return k.novelty_distance; },
              Range::at_least(0), "widths", "a new centre is farther than this from every centre")
          .add(
              "novelty_error", [](K &k) -> double & { return k.novelty_error; }, Range::at_least(0),
              "", "and its |error| exceeds this (standardised targets)")
          .add(
              "max_dictionary", [](K &k) -> int & { return k.max_dictionary; },
              Range::between(1, 100000), "", "largest dictionary")
          .add(
              "passes", [](K &k) -> int & { return k.passes; }, Range::between(1, 1000), "",
              "sweeps over the window per refit");
  return table;
}

void KlmsOptions::validate() const { parameters().check(*this); }

Klms::Klms(KlmsOptions options) : o_(options) { o_.validate(); }

double Klms::evaluate(const Eigen::Ref<const Eigen::RowVectorXd> &x, int *nearest,
                      double *distance2) const {
  double f = 0, best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < size_; ++j) {
    const double d2 = (centres_.row(j) - x).squaredNorm();
    f += coefficients_[j] * std::exp(-gamma_ * d2);
    if (d2 < best) {
      best = d2;
      if (nearest)
        *nearest = j;
    }
  }
  if (distance2)
    *distance2 = best;
  return f;
}

void Klms::fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
               const Eigen::Ref<const Eigen::VectorXd> &y) {
  gamma_ = gamma_for(o_.kernel_width, X);
  const double s2 = 1.0 / (2 * gamma_);
  const double novel2 = o_.novelty_distance * o_.novelty_distance * s2;
  centres_.resize(o_.max_dictionary, X.cols());
  coefficients_.setZero(o_.max_dictionary);
  size_ = 0;
  for (int pass = 0; pass < o_.passes; ++pass)
    for (Eigen::Index l = 0; l < X.rows(); ++l) {
      int nearest = -1;
      double d2 = 0;
      const double e = y[l] - evaluate(X.row(l), &nearest, &d2);
      if (std::abs(e) <= o_.novelty_error)
        continue;
      if (size_ < o_.max_dictionary && (size_ == 0 || d2 > novel2)) {
        centres_.row(size_) = X.row(l);
        coefficients_[size_++] = o_.step_size * e;
      } else {
        coefficients_[nearest] += o_.step_size * e;
      }
    }
}

double Klms::predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) {
  return evaluate(x, nullptr, nullptr);
}

// ---- KRLS (dlib) ----

using Sample = dlib::matrix<double, 0, 1>;
using RbfKernel = dlib::radial_basis_kernel<Sample>;

struct Krls::Impl {
  explicit Impl(const KrlsOptions &o)
      : krls(RbfKernel(0.5), o.tolerance, static_cast<unsigned long>(o.max_dictionary)) {}
  dlib::krls<RbfKernel> krls;
  Sample sample;
  void load(const Eigen::Ref<const Eigen::RowVectorXd> &x) {
    sample.set_size(x.size());
    for (Eigen::Index j = 0; j < x.size(); ++j)
      sample(j) = x[j];
  }
};

const ParameterTable<KrlsOptions> &KrlsOptions::parameters() {
  using K = KrlsOptions;
  static const auto table =
      ParameterTable<K>()
          .add(
              "kernel_width", [](K &k) -> double & { return k.kernel_width; }, Range::at_least(0),
              "", "Gaussian width s; 0 = the median distance of the window's phase points")
          .add(
              "tolerance", [](K &k) -> double & { return k.tolerance; }, Range::above(0), "",
              "nu, Engel's approximate-linear-dependence threshold")
          .add(
              "max_dictionary", [](K &k) -> int & { return k.max_dictionary; },
              Range::between(1, 100000), "", "largest dictionary (dlib drops the oldest)");
  return table;
}

void KrlsOptions::validate() const { parameters().check(*this); }

Krls::Krls(KrlsOptions options) : o_(options) {
  o_.validate();
  impl_ = std::make_unique<Impl>(o_);
}

Krls::~Krls() = default;

void Krls::fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
               const Eigen::Ref<const Eigen::VectorXd> &y) {
  const double gamma = gamma_for(o_.kernel_width, X);
  if (gamma != gamma_) { // dlib's krls keeps its kernel: a new width needs a new object
    gamma_ = gamma;
    impl_->krls = dlib::krls<RbfKernel>(RbfKernel(gamma_), o_.tolerance,
                                        static_cast<unsigned long>(o_.max_dictionary));
  } else {
    impl_->krls.clear_dictionary();
  }
  for (Eigen::Index l = 0; l < X.rows(); ++l) {
    impl_->load(X.row(l));
    impl_->krls.train(impl_->sample, y[l]);
  }
}

double Krls::predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) {
  impl_->load(x);
  return impl_->krls(impl_->sample);
}

std::vector<std::pair<std::string, double>> Krls::counters() const {
  return {{"dictionary", static_cast<double>(impl_->krls.dictionary_size())}};
}

Eigen::MatrixXd Krls::dictionary() const {
  const auto f = impl_->krls.get_decision_function();
  Eigen::MatrixXd D(f.basis_vectors.size(), f.basis_vectors.size() ? f.basis_vectors(0).size() : 0);
  for (long i = 0; i < f.basis_vectors.size(); ++i)
    for (long j = 0; j < f.basis_vectors(i).size(); ++j)
      D(i, j) = f.basis_vectors(i)(j);
  return D;
}

Eigen::VectorXd Krls::coefficients() const {
  const auto f = impl_->krls.get_decision_function();
  Eigen::VectorXd a(f.alpha.size());
  for (long i = 0; i < f.alpha.size(); ++i)
    a[i] = f.alpha(i);
  return a;
}

// ---- epsilon-SVR (libsvm) ----

namespace {
void quiet(const char *) noexcept {} // libsvm prints progress to stdout otherwise
struct ModelDeleter {
  void operator()(svm_model *m) const { svm_free_and_destroy_model(&m); }
};
} // namespace

struct EpsilonSvr::Impl {
  std::vector<svm_node> nodes;  // rows of X, each ending in index -1
  std::vector<svm_node *> rows; // into nodes; the model's SVs point here
  std::vector<double> targets;
  std::vector<svm_node> query;
  svm_parameter parameter{};
  std::unique_ptr<svm_model, ModelDeleter> model;
};

const ParameterTable<SvrOptions> &SvrOptions::parameters() {
  using S = SvrOptions;
  static const auto table =
      ParameterTable<S>()
          .add(
              "kernel_width", [](S &k) -> double & { return k.kernel_width; }, Range::at_least(0),
              "", "Gaussian width s; 0 = the median distance of the window's phase points")
          .add(
              "C", [](S &k) -> double & { return k.C; }, Range::above(0), "",
              "the cost of errors outside the tube")
          .add(
              "epsilon_tube", [](S &k) -> double & { return k.epsilon; }, Range::at_least(0), "",
              "half-width of the insensitive tube (standardised targets)")
          .add(
              "tolerance", [](S &k) -> double & { return k.tolerance; }, Range::above(0), "",
              "libsvm's stopping tolerance");
  return table;
}

void SvrOptions::validate() const { parameters().check(*this); }

EpsilonSvr::EpsilonSvr(SvrOptions options) : o_(options), impl_(std::make_unique<Impl>()) {
  o_.validate();
  static std::once_flag once;
  std::call_once(once, [] { svm_set_print_string_function(&quiet); });
  svm_parameter &p = impl_->parameter;
  p.svm_type = EPSILON_SVR;
  p.kernel_type = RBF;
  p.cache_size = 4;
  p.eps = o_.tolerance;
  p.C = o_.C;
  p.p = o_.epsilon;
  p.shrinking = 1;
  p.probability = 0;
}

EpsilonSvr::~EpsilonSvr() = default;

void EpsilonSvr::fit(const Eigen::Ref<const Eigen::MatrixXd> &X,
                     const Eigen::Ref<const Eigen::VectorXd> &y) {
  Impl &s = *impl_;
  s.model.reset(); // its SVs point into the storage about to be rewritten
  const int L = static_cast<int>(X.rows()), m = static_cast<int>(X.cols());
  s.nodes.resize(static_cast<std::size_t>(L) * (m + 1));
  s.rows.resize(L);
  s.targets.assign(y.data(), y.data() + L);
  for (int l = 0; l < L; ++l) {
    svm_node *row = &s.nodes[static_cast<std::size_t>(l) * (m + 1)];
    for (int j = 0; j < m; ++j)
      row[j] = {j + 1, X(l, j)};
    row[m] = {-1, 0.0};
    s.rows[l] = row;
  }
  s.parameter.gamma = gamma_for(o_.kernel_width, X);
  svm_problem problem{L, s.targets.data(), s.rows.data()};
  if (const char *error = svm_check_parameter(&problem, &s.parameter))
    throw std::invalid_argument(fmt::format("svr: libsvm refused the parameters: {}", error));
  s.model.reset(svm_train(&problem, &s.parameter));
  if (!s.model)
    throw std::runtime_error("svr: libsvm failed to train");
}

double EpsilonSvr::predict(const Eigen::Ref<const Eigen::RowVectorXd> &x) {
  Impl &s = *impl_;
  if (!s.model)
    throw std::logic_error("svr: predict before fit");
  const int m = static_cast<int>(x.size());
  s.query.resize(m + 1);
  for (int j = 0; j < m; ++j)
    s.query[j] = {j + 1, x[j]};
  s.query[m] = {-1, 0.0};
  return svm_predict(s.model.get(), s.query.data());
}

int EpsilonSvr::support_vectors() const {
  return impl_->model ? svm_get_nr_sv(impl_->model.get()) : 0;
}

} // namespace chaostrack::predictor
