#include "chaostrack/predictor/otp_ssct/robust_otp_ssct.hpp"
#include "chaostrack/predictor/otp_ssct/spatiotemporal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace chaostrack::predictor {

const ParameterTable<RobustOtpSsctOptions> &RobustOtpSsctOptions::parameters() {
  using O = RobustOtpSsctOptions;
  static const auto table = [] {
    auto t = ParameterTable<O>()
                 .include(WindowSettings::parameters())
                 .add(
                     "order", [](O &o) -> int & { return o.order; }, Range::between(1, 4), "",
                     "the largest Volterra order p among the candidates 1..order");
    add_weight_parameters(t)
        .choice(
            "ridge", {"gcv", "loo"}, [](const O &o) { return to_string(o.ridge); },
            [](O &o, const std::string &v) { o.ridge = parse_ridge_criterion(v); },
            "the ridge per fit: generalized cross-validation or exact leave-one-out")
        .choice(
            "selection", {"aicc", "cv"},
            [](const O &o) { return o.selection == Selection::aicc ? "aicc" : "cv"; },
            [](O &o, const std::string &v) {
              o.selection = v == "aicc" ? Selection::aicc : Selection::cv;
            },
            "order and memory by AICc or by the ridge's own GCV/LOO score")
        .choice(
            "inputs", {"increments", "levels"},
            [](const O &o) { return o.inputs == Inputs::levels ? "levels" : "increments"; },
            [](O &o, const std::string &v) {
              o.inputs = v == "levels" ? Inputs::levels : Inputs::increments;
            },
            "the Volterra map's inputs: the phase point of the increments, or of the levels")
        .add(
            "reselect", [](O &o) -> int & { return o.reselect; }, Range::between(0, kMaxWindow),
            "samples", "samples between model selections (0: on the first window only)")
        .add(
            "outlier_gate", [](O &o) -> double & { return o.outlier_gate; }, Range::at_least(0),
            "sd",
            "a sample bending the track by this many robust sd of the second differences "
            "is taken as missing (at most 2 in a row); 0: off")
        .choice(
            "forecast", {"direct", "iterated"}, [](const O &o) { return to_string(o.forecast); },
            [](O &o, const std::string &v) { o.forecast = parse_multi_horizon_fit(v); },
            kMultiHorizonFitDoc);
    return t;
  }();
  return table;
}

void RobustOtpSsctOptions::validate() const {
  parameters().check(*this);
  WindowSettings::validate();
}

RobustOtpSsctPredictor::RobustOtpSsctPredictor(RobustOtpSsctOptions options)
    : WindowPredictor(options.window), o_(options), regression_(options.ridge) {
  o_.validate();
  gate_ = o_.outlier_gate;
}

void RobustOtpSsctPredictor::start() {
  const Eigen::Map<const Eigen::VectorXd> history(history_.values.data(), history_.size());
  // Increments: tau 1 and memories 1..4 unless given (AMI and Cao choose an
  // embedding of the levels, not of their increments); levels: AMI and Cao.
  const bool increments = o_.inputs == RobustOtpSsctOptions::Inputs::increments;
  const Embedding e =
      increments ? Embedding{o_.delay > 0 ? o_.delay : 1, o_.memory > 0 ? o_.memory : 4}
                 : choose_embedding(history, o_.delay, o_.memory, o_.max_delay, o_.max_memory);
  const int largest_memory = std::max(2, e.memory);
  for (int m = 1; m <= largest_memory; ++m)
    for (int p = 1; p <= o_.order; ++p)
      candidates_.emplace_back(m, e.delay, p, true);
  // A phase point of increments reaches one sample further back.
  span_ = (largest_memory - 1) * e.delay + (increments ? 1 : 0);
  const int min_w = o_.min_window > 0 ? o_.min_window : span_ + 6;
  const WindowRule rule =
      make_window_rule(o_.window, min_w, o_.max_window, o_.delta, o_.epsilon, o_.dtw_centre);
  window_.emplace(rule, o_.dtw_threshold);
  history_limit_ = rule.max_length;
  window_length_ = rule.base;
  int largest = 0;
  for (const auto &c : candidates_)
    largest = std::max(largest, c.kernel_count());
  X_.resize(rule.max_length, largest);
  z_.resize(rule.max_length);
  y_.resize(rule.max_length);
  weights_.resize(rule.max_length);
  row_weights_.resize(rule.max_length);
  partial_.resize(rule.max_length);
  recency_.resize(rule.max_length);
  newest_.resize(largest);
}

const Eigen::VectorXd &RobustOtpSsctPredictor::inputs(const Eigen::Ref<const Eigen::VectorXd> &z,
                                                      bool fit_scale) {
  if (o_.inputs == RobustOtpSsctOptions::Inputs::levels) {
    u_ = z;
    input_scale_ = 1.0;
    return u_;
  }
  u_.resize(z.size());
  u_[0] = 0.0; // no increment before the window: never a row's input (span_ counts it)
  u_.tail(z.size() - 1) = z.tail(z.size() - 1) - z.head(z.size() - 1);
  if (fit_scale) { // O(1) inputs for the ridge: scaled by the largest increment
    const double largest = u_.cwiseAbs().maxCoeff();
    input_scale_ = largest > 1e-12 ? largest : 1.0;
  }
  u_ /= input_scale_;
  return u_;
}

double RobustOtpSsctPredictor::fit_candidate(int c, const Eigen::Ref<const Eigen::VectorXd> &z,
                                             int rows, RidgeFit &fit) {
  const VolterraStructure &s = candidates_[static_cast<std::size_t>(c)];
  const int D = s.kernel_count();
  for (int k = 0; k < rows; ++k)
    s.features(z, ends_[static_cast<std::size_t>(k)], X_.row(k).head(D));
  regression_.fit(X_.topLeftCorner(rows, D), y_.head(rows), row_weights_.head(rows), fit);
  return o_.selection == RobustOtpSsctOptions::Selection::aicc ? fit.aicc : fit.score;
}

int RobustOtpSsctPredictor::build_rows(const Eigen::Ref<const Eigen::VectorXd> &z, int offset,
                                       int ahead, bool only_clean) {
  const std::vector<char> &observed = history_.observed;
  const auto clean = [&](int end) {
    if (!observed[static_cast<std::size_t>(offset + end + ahead)])
      return false;
    for (int j = 0; j <= span_; ++j) // every sample the row's inputs reach
      if (!observed[static_cast<std::size_t>(offset + end - j)])
        return false;
    return true;
  };
  ends_.clear();
  int rows = 0;
  for (int end = span_; end + ahead < z.size(); ++end) {
    if (only_clean && !clean(end))
      continue;
    ends_.push_back(end);
    y_[rows] = (z[end + ahead] - z[end]) / input_scale_;
    row_weights_[rows] = weights_[end - span_];
    ++rows;
  }
  return rows;
}

double RobustOtpSsctPredictor::fit_and_predict() {
  const int available = history_.size();
  const Eigen::Map<const Eigen::VectorXd> all(history_.values.data(), available);
  const std::vector<char> &observed = history_.observed;
  const int W = update_window(o_.dynamic_window);
  window_used_ = W;
  const auto raw = all.tail(W);
  norm_ = Normalisation::of(raw);
  auto z = z_.head(W);
  z = (raw.array() - norm_.centre) / norm_.scale;
  const Eigen::VectorXd &u = inputs(z, true);
  const int L = W - 1 - span_; // phase points ending at span..W-2
  const int offset = available - W;
  const VolterraStructure &largest = candidates_.back();
  if (o_.spatiotemporal_weights) { // Eqs. 15-17, 22 for the largest candidate
    double rho = o_.rho;
    const double floor = std::max(1e-9, 0.01 * raw.cwiseAbs().maxCoeff());
    if (rho == 0 && W > o_.sigma)
      rho = median_relative_change(raw, o_.sigma, floor, changes_);
    significant_points(raw, rho, o_.sigma, floor, points_);
    recency(W, recency_.head(W));
    spatiotemporal_features(recency_.head(W), points_, partial_.head(W));
    spatiotemporal_weights(largest, partial_.head(W), span_, L, weights_.head(L));
  }
  if (!o_.spatiotemporal_weights)
    weights_.head(std::max(L, 0)).setOnes();
  // Rows touching a stand-in for a missing sample are left out while at
  // least 5 remain (the learners' rule): the fit is of observed samples.
  int rows = build_rows(z, offset, 1, true);
  if (rows < 5)
    rows = build_rows(z, offset, 1, false);
  if (row_weights_.head(rows).sum() <= 0)
    row_weights_.head(rows).setOnes();

  double prediction = raw[W - 1]; // persistence until a model is fitted
  if (rows >= 2) {
    const bool select = chosen_ < 0 || (o_.reselect > 0 && since_selection_ >= o_.reselect);
    if (select) {
      double best = std::numeric_limits<double>::infinity();
      int best_c = static_cast<int>(candidates_.size()) - 1;
      for (int c = 0; c < static_cast<int>(candidates_.size()); ++c) {
        const double score = fit_candidate(c, u, rows, trial_);
        if (score < best) { // ties keep the smaller model
          best = score;
          best_c = c;
        }
      }
      chosen_ = best_c;
      since_selection_ = 0;
      ++selections_;
    }
    fit_candidate(chosen_, u, rows, fit_);
    ++fits_;
    ++since_selection_;
    const VolterraStructure &s = candidates_[static_cast<std::size_t>(chosen_)];
    auto row = newest_.head(s.kernel_count());
    s.features(u, W - 1, row);
    prediction =
        norm_.centre + norm_.scale * (z[W - 1] + input_scale_ * row.dot(fit_.coefficients));
  }
  if (guard_prediction(raw, prediction, observed.data() + offset))
    ++fallbacks_;
  return prediction;
}

std::optional<double> RobustOtpSsctPredictor::direct(int h) {
  const int W = window_used_, available = history_.size(), offset = available - W;
  if (chosen_ < 0 || W - h - span_ < 10)
    return std::nullopt;
  const auto z = z_.head(W);
  const Eigen::VectorXd &u = u_; // the last fit's inputs, at its scale
  // At least 10 rows and twice the features: fewer fit a long horizon
  // wildly (measured), and the iterated map is used instead.
  const VolterraStructure &chosen = candidates_[static_cast<std::size_t>(chosen_)];
  const int needed = std::max(10, 2 * chosen.kernel_count());
  int rows = build_rows(z, offset, h, true);
  if (rows < needed)
    rows = build_rows(z, offset, h, false);
  if (rows < needed)
    return std::nullopt;
  if (row_weights_.head(rows).sum() <= 0)
    row_weights_.head(rows).setOnes();
  fit_candidate(chosen_, u, rows, direct_fit_);
  ++direct_fits_;
  auto row = newest_.head(chosen.kernel_count());
  chosen.features(u, W - 1, row);
  return norm_.centre + norm_.scale * (z[W - 1] + input_scale_ * row.dot(direct_fit_.coefficients));
}

bool RobustOtpSsctPredictor::forecast(const std::vector<double> &times, ScalarForecast &out) {
  if (!predicted_ || times.empty())
    return false;
  if (o_.forecast == RobustOtpSsctOptions::Forecast::direct) {
    out.mean.resize(times.size());
    out.variance.clear();
    std::vector<std::size_t> iterated; // horizons with too few rows for a fit of their own
    for (std::size_t i = 0; i < times.size(); ++i) {
      const int h = samples_ahead(t_, t_next_, times[i]);
      const std::optional<double> v = h == 1 ? std::optional<double>(*pending_) : direct(h);
      if (v)
        out.mean[i] = *v;
      else
        iterated.push_back(i);
    }
    if (iterated.empty())
      return true;
    std::vector<double> rest;
    for (std::size_t i : iterated)
      rest.push_back(times[i]);
    ScalarForecast more;
    iterated_forecast(rest, more);
    for (std::size_t k = 0; k < iterated.size(); ++k)
      out.mean[iterated[k]] = more.mean[k];
    return true;
  }
  iterated_forecast(times, out);
  return true;
}

void RobustOtpSsctPredictor::iterated_forecast(const std::vector<double> &times,
                                               ScalarForecast &out) {
  Eigen::VectorXd z;
  const auto map = [&](const Eigen::Ref<const Eigen::VectorXd> &series) {
    z = (series.array() - norm_.centre) / norm_.scale;
    const Eigen::Index last = z.size() - 1;
    if (chosen_ < 0)
      return series[last];
    const VolterraStructure &s = candidates_[static_cast<std::size_t>(chosen_)];
    auto row = newest_.head(s.kernel_count());
    s.features(inputs(z, false), static_cast<int>(last), row); // at the fit's scale
    return norm_.centre + norm_.scale * (z[last] + input_scale_ * row.dot(fit_.coefficients));
  };
  window_forecast(t_, t_next_, times, history_.values, history_.observed, window_length_, *pending_,
                  map, iterates_, out);
}

std::vector<std::pair<std::string, double>> RobustOtpSsctPredictor::counters() const {
  std::vector<std::pair<std::string, double>> c = {
      {"fits", static_cast<double>(fits_)},
      {"selections", static_cast<double>(selections_)},
      {"fallbacks", static_cast<double>(fallbacks_)},
      {"rejected", static_cast<double>(rejected_)},
      {"window", static_cast<double>(window_length_)},
      {"direct_fits", static_cast<double>(direct_fits_)}};
  if (const VolterraStructure *s = structure()) {
    c.emplace_back("tau", s->delay());
    c.emplace_back("m", s->memory());
    c.emplace_back("p", s->order());
    c.emplace_back("dof", fit_.dof);
  }
  return c;
}

} // namespace chaostrack::predictor
