#include "chaostrack/predictor/reservoir/ngrc.hpp"
#include "chaostrack/predictor/otp_ssct/window_support.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace chaostrack::predictor {

const ParameterTable<NgrcOptions> &NgrcOptions::parameters() {
  using O = NgrcOptions;
  static const auto table =
      ParameterTable<O>()
          .add(
              "delays", [](O &o) -> int & { return o.delays; }, Range::between(1, 10), "",
              "k, delayed states in the linear part")
          .add(
              "skip", [](O &o) -> int & { return o.skip; }, Range::between(1, 100), "samples",
              "s, samples between the delayed states")
          .add(
              "degree", [](O &o) -> int & { return o.degree; }, Range::between(1, 3), "",
              "the largest degree of the monomials of the linear part")
          .add(
              "ridge", [](O &o) -> double & { return o.ridge; }, Range::at_least(0), "",
              "ridge lambda on the normalised features (criterion fixed)")
          .choice(
              "criterion", {"fixed", "gcv", "loo"},
              [](const O &o) { return to_string(o.criterion); },
              [](O &o, const std::string &v) { o.criterion = parse_ridge_criterion(v); },
              "the ridge: fixed (the paper's), or chosen per fit by GCV or leave-one-out")
          .add(
              "window", [](O &o) -> int & { return o.window; }, Range::between(2, kMaxWindow),
              "samples", "training samples, refitted at every step")
          .choice(
              "forecast", {"direct", "iterated"}, [](const O &o) { return to_string(o.forecast); },
              [](O &o, const std::string &v) { o.forecast = parse_multi_horizon_fit(v); },
              kMultiHorizonFitDoc);
  return table;
}

void NgrcOptions::validate() const {
  parameters().check(*this);
  const int span = (delays - 1) * skip;
  if (window < span + 7)
    throw ParameterError("window", fmt::format("window {} is too short for k = {} delays {} "
                                               "samples apart: it needs at least {} samples",
                                               window, delays, skip, span + 7));
}

NgrcPredictor::NgrcPredictor(NgrcOptions options, int dimension)
    : o_(options), dimension_(dimension), regression_(options.criterion, options.ridge) {
  o_.validate();
  if (dimension < 1)
    throw std::invalid_argument(fmt::format("ngrc: dimension {} must be at least 1", dimension));
  span_ = (o_.delays - 1) * o_.skip;
  const int linear = o_.delays * dimension_;
  // Unique monomials of degree 2..degree: index tuples i1 <= i2 <= ...
  std::vector<int> tuple;
  const std::function<void(int, int)> add = [&](int from, int left) {
    if (left == 0) {
      monomials_.push_back(tuple);
      return;
    }
    for (int i = from; i < linear; ++i) {
      tuple.push_back(i);
      add(i, left - 1);
      tuple.pop_back();
    }
  };
  for (int d = 2; d <= o_.degree; ++d)
    add(0, d);
  features_ = 1 + linear + static_cast<int>(monomials_.size());
  history_.resize(dimension_, 2 * o_.window + 2);
  observed_.assign(static_cast<std::size_t>(history_.cols()), 1);
  X_.resize(o_.window, features_);
  Y_.resize(o_.window, dimension_);
  W_.setZero(features_, dimension_);
  row_.resize(features_);
  linear_.resize(linear);
  prediction_.resize(dimension_);
  centre_.setZero(dimension_);
}

void NgrcPredictor::features(const Eigen::Ref<const Eigen::MatrixXd> &z, int n,
                             Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) const {
  for (int j = 0; j < o_.delays; ++j)
    linear_.segment(j * dimension_, dimension_) = z.col(n - j * o_.skip);
  out[0] = 1.0;
  out.segment(1, linear_.size()) = linear_.transpose();
  Eigen::Index k = 1 + linear_.size();
  for (const auto &m : monomials_) {
    double v = 1.0;
    for (const int i : m)
      v *= linear_[i];
    out[k++] = v;
  }
}

void NgrcPredictor::push(const Eigen::Ref<const Eigen::VectorXd> &x, bool observed) {
  if (count_ == history_.cols()) { // keep the newest window, contiguous
    const int keep = o_.window;
    history_.leftCols(keep) = history_.middleCols(count_ - keep, keep).eval();
    std::copy(observed_.end() - keep, observed_.end(), observed_.begin());
    count_ = keep;
  }
  history_.col(count_) = x;
  observed_[static_cast<std::size_t>(count_)] = observed ? 1 : 0;
  ++count_;
}

Eigen::VectorXd NgrcPredictor::next_of(const Eigen::Ref<const Eigen::MatrixXd> &z, int last) const {
  features(z, last, row_);
  return z.col(last) + (row_ * W_).transpose();
}

void NgrcPredictor::fit_and_predict() {
  const int n = o_.window, first = count_ - n;
  const auto raw = history_.middleCols(first, n);
  centre_ = raw.rowwise().mean();
  scale_ = (raw.colwise() - centre_).cwiseAbs().maxCoeff();
  if (!(scale_ > 1e-12))
    scale_ = 1.0;
  z_ = (raw.colwise() - centre_) / scale_;
  const int rows = build_rows(1, X_, Y_);
  const auto X = X_.topRows(rows);
  if (o_.criterion == RidgeCriterion::fixed) { // their Eq. 4: W = (X'X + lambda I)^-1 X'Y
    A_.noalias() = X.transpose() * X;
    A_.diagonal().array() += o_.ridge;
    W_ = A_.ldlt().solve(X.transpose() * Y_.topRows(rows));
  } else {
    for (int a = 0; a < dimension_; ++a) {
      regression_.fit(X, Y_.col(a).head(rows), Eigen::VectorXd(), fit_);
      W_.col(a) = fit_.coefficients;
    }
  }
  ++fits_;
  if (!W_.allFinite())
    W_.setZero(); // a singular system: persistence, guarded below
  const Eigen::VectorXd z_next = next_of(z_, n - 1);
  for (int a = 0; a < dimension_; ++a) {
    double value = centre_[a] + scale_ * z_next[a];
    const Eigen::VectorXd axis = raw.row(a).transpose();
    if (guard_prediction(axis, value, observed_.data() + first))
      ++fallbacks_;
    prediction_[a] = value;
  }
}

const Eigen::VectorXd *NgrcPredictor::step(double t,
                                           const Eigen::Ref<const Eigen::VectorXd> &observation,
                                           bool valid, double t_next) {
  t_ = t;
  t_next_ = t_next;
  predicted_ = false;
  const bool observed = valid && observation.allFinite();
  if (!observed && count_ == 0)
    return nullptr;
  if (observed)
    push(observation, true);
  else
    push(has_prediction_ ? prediction_ : Eigen::VectorXd(history_.col(count_ - 1)), false);
  if (count_ < o_.window)
    return nullptr;
  fit_and_predict();
  has_prediction_ = predicted_ = true;
  return &prediction_;
}

bool NgrcPredictor::insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) {
  const auto offset = late_offset(t_, t_next_, t);
  if (!offset || observation.size() != dimension_ || !observation.allFinite())
    return false;
  if (count_ == 0) { // the first value: it stands in for the samples after it
    if (*offset >= history_.cols() / 2)
      return false;
    for (int i = 0; i <= *offset; ++i)
      push(observation, i == 0);
    return true;
  }
  const int at = count_ - 1 - *offset;
  if (at < 0 || observed_[static_cast<std::size_t>(at)])
    return false;
  const bool newest = std::none_of(observed_.begin() + at + 1, observed_.begin() + count_,
                                   [](char o) { return o != 0; });
  history_.col(at) = observation;
  observed_[static_cast<std::size_t>(at)] = 1;
  for (int a = 0; a < dimension_; ++a)
    refill_standins(
        at, count_, observed_.data(), [&](int i) { return history_(a, i); },
        [&](int i, double v) { history_(a, i) = v; });
  if (newest && has_prediction_) // the next stand-in continues it
    for (int a = 0; a < dimension_; ++a)
      prediction_[a] =
          continue_series(count_, observed_.data(), [&](int i) { return history_(a, i); });
  return true;
}

int NgrcPredictor::build_rows(int ahead, Eigen::MatrixXd &X, Eigen::MatrixXd &Y) const {
  const int n = o_.window, first = count_ - n;
  if (X.rows() < n - ahead - span_)
    X.resize(n - ahead - span_, features_);
  if (Y.rows() < X.rows())
    Y.resize(X.rows(), dimension_);
  const auto clean = [&](int end) {
    if (!observed_[static_cast<std::size_t>(first + end + ahead)])
      return false;
    for (int j = 0; j <= span_; j += o_.skip)
      if (!observed_[static_cast<std::size_t>(first + end - j)])
        return false;
    return true;
  };
  const auto build = [&](bool only_clean) {
    int rows = 0;
    for (int end = span_; end + ahead < n; ++end) {
      if (only_clean && !clean(end))
        continue;
      features(z_, end, X.row(rows));
      Y.row(rows) = (z_.col(end + ahead) - z_.col(end)).transpose();
      ++rows;
    }
    return rows;
  };
  const int rows = build(true);
  return rows < 5 ? build(false) : rows;
}

bool NgrcPredictor::direct(const std::vector<int> &steps) {
  const int n = o_.window;
  features(z_, n - 1, row_);
  direct_.resize(dimension_, static_cast<Eigen::Index>(steps.size()));
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const int h = steps[i];
    // The newest row is h samples back: its target is the newest sample.
    const int rows = build_rows(h, Xd_, Yd_);
    if (rows < 2)
      return false;
    const auto X = Xd_.topRows(rows);
    Eigen::MatrixXd &W = direct_weights_;
    W.resize(features_, dimension_);
    if (o_.criterion == RidgeCriterion::fixed) { // Eq. 4 with this horizon's targets
      A_.noalias() = X.transpose() * X;
      A_.diagonal().array() += o_.ridge;
      W = A_.ldlt().solve(X.transpose() * Yd_.topRows(rows));
    } else { // one factorisation for the axes, the ridge per axis
      for (int a = 0; a < dimension_; ++a) {
        if (a == 0)
          regression_.fit(X, Yd_.col(a).head(rows), Eigen::VectorXd(), fit_);
        else
          regression_.solve(Yd_.col(a).head(rows), fit_);
        W.col(a) = fit_.coefficients;
      }
    }
    if (!W.allFinite())
      return false;
    direct_.col(static_cast<Eigen::Index>(i)) =
        centre_ + scale_ * (z_.col(n - 1) + (row_ * W).transpose());
  }
  ++direct_fits_;
  return true;
}

bool NgrcPredictor::forecast(const std::vector<double> &times, Forecast &out) {
  if (!predicted_ || times.empty())
    return false;
  out.mean.resize(dimension_, static_cast<Eigen::Index>(times.size()));
  out.covariance.clear();
  if (o_.forecast == NgrcOptions::Forecast::direct) {
    std::vector<int> steps;
    for (const double time : times) {
      const int h = samples_ahead(t_, t_next_, time);
      if (h > 1 && (steps.empty() || steps.back() != h))
        steps.push_back(h);
    }
    if (steps.empty() || direct(steps)) {
      for (std::size_t i = 0; i < times.size(); ++i) {
        const int h = samples_ahead(t_, t_next_, times[i]);
        const auto at = std::find(steps.begin(), steps.end(), h) - steps.begin();
        out.mean.col(static_cast<Eigen::Index>(i)) =
            h == 1 ? prediction_ : Eigen::VectorXd(direct_.col(at));
      }
      return true;
    } // too few rows for the horizons asked: iterated
  }
  const int steps = samples_ahead(t_, t_next_, times.back());
  const int n = o_.window, first = count_ - n;
  // The window and its iterates, in metres and normalised; iterates unobserved.
  Eigen::MatrixXd raw(dimension_, n + steps), z(dimension_, n + steps);
  raw.leftCols(n) = history_.middleCols(first, n);
  std::vector<char> observed(observed_.begin() + first, observed_.begin() + count_);
  observed.resize(static_cast<std::size_t>(n + steps), 0);
  raw.col(n) = prediction_;
  for (int j = n + 1; j < n + steps; ++j) {
    z.leftCols(j) = (raw.leftCols(j).colwise() - centre_) / scale_;
    const Eigen::VectorXd z_next = next_of(z.leftCols(j), j - 1);
    for (int a = 0; a < dimension_; ++a) {
      double value = centre_[a] + scale_ * z_next[a];
      const Eigen::VectorXd axis = raw.row(a).head(j).transpose();
      guard_prediction(axis, value, observed.data());
      raw(a, j) = value;
    }
  }
  for (std::size_t i = 0; i < times.size(); ++i)
    out.mean.col(static_cast<Eigen::Index>(i)) =
        raw.col(n - 1 + samples_ahead(t_, t_next_, times[i]));
  return true;
}

Counters NgrcPredictor::counters() const {
  return {{"fits", {static_cast<double>(fits_)}},
          {"fallbacks", {static_cast<double>(fallbacks_)}},
          {"features", {static_cast<double>(features_)}},
          {"direct_fits", {static_cast<double>(direct_fits_)}}};
}

void register_reservoir(PredictorRegistry &registry) {
  registry.add(whole_type("ngrc",
                          "Next-generation reservoir computing: delayed states and their "
                          "monomials, ridge on increments",
                          NgrcOptions::parameters(),
                          [](const NgrcOptions &o, int axes) -> std::unique_ptr<Predictor> {
                            return std::make_unique<NgrcPredictor>(o, axes);
                          }));
}

} // namespace chaostrack::predictor
