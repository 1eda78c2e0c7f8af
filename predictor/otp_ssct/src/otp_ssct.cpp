#include "chaostrack/predictor/otp_ssct/otp_ssct.hpp"
#include "chaostrack/predictor/otp_ssct/robust_otp_ssct.hpp"

#include "chaostrack/predictor/identification/beetle_antennae_search.hpp"
#include "chaostrack/predictor/identification/genetic_algorithm.hpp"
#include "chaostrack/predictor/identification/improved_particle_swarm.hpp"
#include "chaostrack/predictor/identification/volterra.hpp"
#include "chaostrack/predictor/otp_ssct/embedding.hpp"
#include "chaostrack/predictor/otp_ssct/spatiotemporal.hpp"
#include "chaostrack/predictor/otp_ssct/window_support.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaostrack::predictor {
namespace {
constexpr double kNoError = 0.0; // error of a sample no prediction was made for
}

const ParameterTable<OtpSsctOptions> &OtpSsctOptions::parameters() {
  using O = OtpSsctOptions;
  static const auto table = [] {
    auto t = ParameterTable<O>()
                 .include(WindowSettings::parameters())
                 .add(
                     "order", [](O &o) -> int & { return o.order; }, Range::between(1, 6), "",
                     "Volterra order p (Eq. 37)")
                 .add(
                     "constant", [](O &o) -> bool & { return o.constant; }, Range::any(), "",
                     "with the constant kernel h0 (Eq. 14's sum from k = 0)");
    add_weight_parameters(t)
        .add(
            "residual_compensation", [](O &o) -> bool & { return o.residual_compensation; },
            Range::any(), "", "residual compensation (Eqs. 23-25)")
        .add(
            "normalise", [](O &o) -> bool & { return o.normalise; }, Range::any(), "",
            "centre and scale each window before the features are built")
        .choice(
            "identifier", {"pso", "ipso", "ga", "bas"},
            [](const O &o) { return to_string(o.search); },
            [](O &o, const std::string &v) { o.search = parse_search(v); },
            "the search (experiment 2); otp-ssct-wls solves the fitness exactly")
        .add(
            "warm_iterations", [](O &o) -> int & { return o.warm_iterations; },
            Range::between(0, kMaxIterations), "",
            "iterations of each later, warm-started identification")
        .add(
            "stall_iterations", [](O &o) -> int & { return o.stall_iterations; },
            Range::between(0, kMaxIterations), "",
            "a warm search stops once this many iterations improved by < 1e-6 relative")
        .include(PsoOptions::parameters(), [](O &o) -> PsoOptions & { return o.pso; });
    return t;
  }();
  return table;
}

void OtpSsctOptions::validate() const {
  parameters().check(*this);
  WindowSettings::validate();
  pso.validate();
  // The largest model these settings can choose, and what its windows and
  // swarm hold (features of every window row, 4 vectors per particle).
  const int m = memory > 0 ? memory : max_memory;
  const double kernels = VolterraStructure::count_kernels(m, order, constant);
  const char *key = memory > 0 ? "m" : "max_m";
  if (kernels > VolterraStructure::kMaxKernels)
    throw ParameterError(key,
                         fmt::format("order {} with {} = {} makes {} Volterra kernels, more "
                                     "than {}: lower order or {}",
                                     order, key, m, kernels, VolterraStructure::kMaxKernels, key));
  const double rows = std::max(max_window > 0 ? max_window : 4.0 * window, 1.0 * window);
  const double doubles = kernels * (rows + (exact ? 0.0 : 4.0 * pso.population));
  constexpr double kMaxDoubles = 1 << 27; // 1 GiB
  if (doubles > kMaxDoubles)
    throw ParameterError(key,
                         fmt::format("order {} with {} = {} makes {} Volterra kernels; with "
                                     "windows of up to {} rows{} they need {:.1f} GiB, more "
                                     "than 1 GiB: lower order, {}, max_window{}",
                                     order, key, m, kernels, rows,
                                     exact ? "" : fmt::format(" and {} particles", pso.population),
                                     doubles * 8 / (1 << 30), key, exact ? "" : " or population"));
}

OtpSsctPredictor::OtpSsctPredictor(OtpSsctOptions options) : o_(std::move(options)) {
  o_.validate();
  make_searches(); // here, so bad settings of the search throw now
  const int cap = 2 * (std::max(o_.max_window > 0 ? o_.max_window : 4 * o_.window, o_.window) + 64);
  buffer_.setZero(cap);
  model_error_.setZero(cap);
  final_error_.setZero(cap);
  observed_.assign(cap, 1);
}

void OtpSsctPredictor::push(double value, bool observed) {
  if (end_ == buffer_.size()) { // keep the newest half, contiguous
    const int keep = static_cast<int>(buffer_.size()) / 2;
    const int from = end_ - keep;
    buffer_.head(keep) = buffer_.segment(from, keep).eval();
    model_error_.head(keep) = model_error_.segment(from, keep).eval();
    final_error_.head(keep) = final_error_.segment(from, keep).eval();
    std::copy(observed_.begin() + from, observed_.begin() + from + keep, observed_.begin());
    begin_ = std::max(0, begin_ - from);
    end_ = keep;
  }
  // The online errors of the predictions made one step earlier (Eq. 9, 25).
  // A prediction made from a stand-in says nothing of the model: no error.
  const bool scored = observed && !pending_from_standin_;
  model_error_[end_] = scored && pending_model_ ? value - *pending_model_ : kNoError;
  final_error_[end_] = scored && pending_final_ ? value - *pending_final_ : kNoError;
  observed_[end_] = observed ? 1 : 0;
  buffer_[end_++] = value;
  ++count_;
}

OtpSsctOptions::Search parse_search(const std::string &name) {
  using S = OtpSsctOptions::Search;
  for (S s : {S::pso, S::ipso, S::ga, S::bas})
    if (name == to_string(s))
      return s;
  throw std::invalid_argument(
      fmt::format("unknown identifier '{}' (expected pso, ipso, ga or bas)", name));
}

std::string to_string(OtpSsctOptions::Search search) {
  switch (search) {
  case OtpSsctOptions::Search::ipso:
    return "ipso";
  case OtpSsctOptions::Search::ga:
    return "ga";
  case OtpSsctOptions::Search::bas:
    return "bas";
  default:
    return "pso";
  }
}

// The first identification at the full budget, later ones warm-started with
// at most warm_iterations and the stall rule, each its own stream of the axis's seed.
void OtpSsctPredictor::make_searches() {
  const auto make = [&](int iterations, int stall,
                        std::uint64_t seed) -> std::unique_ptr<Identifier> {
    if (o_.search == OtpSsctOptions::Search::pso) {
      PsoOptions p = o_.pso;
      p.iterations = iterations;
      p.stall_iterations = stall;
      p.seed = seed;
      return std::make_unique<ParticleSwarm>(p);
    }
    SearchOptions s;
    s.population = o_.pso.population;
    s.iterations = iterations;
    s.lower = o_.pso.lower;
    s.upper = o_.pso.upper;
    s.warm_start_spread = o_.pso.warm_start_spread;
    s.stall_iterations = stall;
    s.stall_tolerance = o_.pso.stall_tolerance;
    s.seed = seed;
    switch (o_.search) {
    case OtpSsctOptions::Search::ipso: {
      IpsoOptions i;
      i.search = s;
      i.inertia = o_.pso.inertia;
      i.velocity_clamp = o_.pso.velocity_clamp;
      return std::make_unique<ImprovedParticleSwarm>(i);
    }
    case OtpSsctOptions::Search::ga: {
      GaOptions g;
      g.search = s;
      return std::make_unique<GeneticAlgorithm>(g);
    }
    default: {
      BasOptions b;
      b.search = s;
      return std::make_unique<BeetleAntennaeSearch>(b);
    }
    }
  };
  first_search_ =
      make(o_.pso.iterations, o_.pso.stall_iterations, derive_seed(o_.pso.seed, {kFirstSearch}));
  warm_search_ =
      make(o_.warm_iterations, o_.stall_iterations, derive_seed(o_.pso.seed, {kWarmSearch}));
}

void OtpSsctPredictor::start() {
  const int n = end_ - begin_;
  const auto history = buffer_.segment(begin_, n);
  const Embedding e = choose_embedding(history, o_.delay, o_.memory, o_.max_delay, o_.max_memory);
  structure_.emplace(e.memory, e.delay, o_.order, o_.constant);
  const int D = structure_->kernel_count();
  const int min_w = o_.min_window > 0 ? o_.min_window : structure_->span() + D + 2;
  const WindowRule rule =
      make_window_rule(o_.window, min_w, o_.max_window, o_.delta, o_.epsilon, o_.dtw_centre);
  const int base = rule.base;
  if (buffer_.size() < 2 * (rule.max_length + 64)) { // room for the largest window
    const Eigen::VectorXd keep = buffer_.segment(begin_, n);
    const std::vector<char> keep_observed(observed_.begin() + begin_, observed_.begin() + end_);
    buffer_.setZero(2 * (rule.max_length + 64));
    model_error_.setZero(buffer_.size());
    final_error_.setZero(buffer_.size());
    observed_.assign(buffer_.size(), 1);
    std::copy(keep_observed.begin(), keep_observed.end(), observed_.begin());
    buffer_.head(n) = keep;
    begin_ = 0;
    end_ = n;
  }
  window_.emplace(rule, o_.dtw_threshold);
  history_limit_ = rule.max_length;
  window_length_ = base;
  // Work arrays at their largest, so steps do not allocate.
  X_.resize(rule.max_length, D);
  y_.resize(rule.max_length);
  beta_.resize(rule.max_length);
  partial_.resize(rule.max_length);
  recency_.resize(rule.max_length);
  errors_.resize(rule.max_length);
  z_.resize(rule.max_length);
  newest_.resize(D);
  changes_.reserve(rule.max_length);
  rows_.reserve(rule.max_length);
  points_.reserve(rule.max_length);
}

double OtpSsctPredictor::identify_and_predict() {
  const VolterraStructure &s = *structure_;
  const int available = end_ - begin_;
  int W = window_length_;
  if (o_.dynamic_window) {
    if (identifications_ == 0)
      window_->reset(buffer_.segment(end_ - W, W), final_error_.segment(end_ - W, W));
    else
      W = window_->update(buffer_.segment(begin_, available),
                          final_error_.segment(begin_, available));
  }
  W = std::min(W, available);
  window_length_ = W;
  const int w0 = end_ - W; // window = buffer_[w0, end_)
  const auto raw = buffer_.segment(w0, W);
  const Normalisation norm = o_.normalise ? Normalisation::of(raw) : Normalisation{};
  norm_ = norm;
  const double centre = norm.centre, scale = norm.scale;
  auto z = z_.head(W);
  z = (raw.array() - centre) / scale;
  // SCP_k (Eq. 14): phase points ending at window positions span..W-2, each
  // predicting the next sample.
  const int first = s.span(), L = W - 1 - first;
  for (int l = 0; l < L; ++l) {
    s.features(z, first + l, X_.row(l));
    y_[l] = z[first + l + 1];
  }
  auto weights = beta_.head(L);
  if (o_.spatiotemporal_weights) {
    double rho = o_.rho;
    const double magnitude = raw.cwiseAbs().maxCoeff();
    const double floor = std::max(1e-9, 0.01 * magnitude);
    if (rho == 0 && W > o_.sigma)
      rho = median_relative_change(raw, o_.sigma, floor, changes_);
    significant_points(raw, rho, o_.sigma, floor, points_);
    if (recency_length_ != W) { // a_l depends on the window length only
      recency(W, recency_.head(W));
      recency_length_ = W;
    }
    spatiotemporal_features(recency_.head(W), points_, partial_.head(W));
    spatiotemporal_weights(s, partial_.head(W), first, L, weights);
  }
  // Rows touching a stand-in for a missing sample are left out, so the model
  // is identified on observed samples only (while enough rows remain):
  // fitting the window exactly would otherwise fit our own past predictions.
  int rows = L;
  rows_.clear();
  for (int l = 0; l < L; ++l) {
    bool clean = observed_[w0 + first + l + 1] != 0;
    for (int j = 0; j < s.memory() && clean; ++j)
      clean = observed_[w0 + first + l - j * s.delay()] != 0;
    if (clean)
      rows_.push_back(l);
  }
  const int D = s.kernel_count();
  if (static_cast<int>(rows_.size()) < L && static_cast<int>(rows_.size()) >= D + 2) {
    rows = static_cast<int>(rows_.size());
    for (int k = 0; k < rows; ++k) { // in place: rows_[k] >= k
      X_.row(k) = X_.row(rows_[k]);
      y_[k] = y_[rows_[k]];
      beta_[k] = beta_[rows_[k]];
    }
  } else {
    rows_.resize(L);
    for (int l = 0; l < L; ++l)
      rows_[l] = l;
  }
  const auto Xl = X_.topRows(rows);
  const auto yl = y_.head(rows);
  const IdentificationProblem::Weights weight_view(beta_.head(rows));
  const IdentificationProblem::Weights *w = o_.spatiotemporal_weights ? &weight_view : nullptr;
  IdentificationResult &result = result_;
  if (o_.exact) {
    wls_.identify_into({Xl, yl, w}, result);
  } else if (identifications_ == 0 || kernels_.size() != Xl.cols()) {
    first_search_->identify_into({Xl, yl, w}, result); // the paper's initial population
  } else {
    warm_search_->identify_into({Xl, yl, w, &kernels_}, result); // from the saved optimum
  }
  ++identifications_;
  kernels_ = result.kernels;

  s.features(z, W - 1, newest_);
  pending_from_standin_ = false;
  for (int j = 0; j < s.memory(); ++j)
    pending_from_standin_ = pending_from_standin_ || !observed_[end_ - 1 - j * s.delay()];
  double z_next = newest_.dot(kernels_);
  const double model = centre + scale * z_next;
  pending_model_ = model;
  double prediction = model;
  if (o_.residual_compensation &&
      !pending_from_standin_) { // Eq. 25 is learnt on observed phase points
    // Errors of the model's online predictions of the samples the rows predict.
    for (int k = 0; k < rows; ++k)
      errors_[k] = model_error_[w0 + first + rows_[k] + 1] / scale;
    if (compensator_.fit(Xl, errors_.head(rows)))
      prediction += scale * compensator_.correction(newest_);
  }
  // A wild or non-finite prediction falls back to constant velocity.
  if (guard_prediction(raw, prediction, observed_.data() + w0)) {
    pending_model_ = prediction;
    ++fallbacks_;
  }
  return prediction;
}

std::optional<double> OtpSsctPredictor::step(double t, std::optional<double> value, double t_next) {
  // A missing sample keeps the time axis with the last prediction standing
  // in for it (before any prediction: the last sample).
  t_ = t;
  t_next_ = t_next;
  predicted_ = false;
  const bool observed = value && std::isfinite(*value);
  if (!observed && count_ == 0)
    return std::nullopt;
  const double x = observed ? *value : pending_final_ ? *pending_final_ : buffer_[end_ - 1];
  push(x, observed);
  if (!structure_) {
    if (end_ - begin_ < o_.window)
      return std::nullopt; // shorter than the first window: no prediction yet
    start();
  }
  if (end_ - begin_ < window_length_)
    return std::nullopt;
  begin_ = std::max(begin_, end_ - history_limit_); // the longest window is all that is kept
  const double prediction = identify_and_predict();
  pending_final_ = prediction;
  predicted_ = true;
  return prediction;
}

bool OtpSsctPredictor::insert(double t, double value) {
  const auto offset = late_offset(t_, t_next_, t);
  if (!offset || !std::isfinite(value))
    return false;
  if (count_ == 0) { // the first value: it stands in for the samples after it
    if (*offset >= buffer_.size() / 2)
      return false;
    for (int i = 0; i <= *offset; ++i)
      push(value, i == 0);
    return true;
  }
  const int at = end_ - 1 - *offset;
  if (at < begin_ || observed_[static_cast<std::size_t>(at)])
    return false;
  const bool newest = std::none_of(observed_.begin() + at + 1, observed_.begin() + end_,
                                   [](char o) { return o != 0; });
  buffer_[at] = value;
  observed_[static_cast<std::size_t>(at)] = 1;
  model_error_[at] = final_error_[at] = kNoError;
  refill_standins(
      at - begin_, end_ - begin_, observed_.data() + begin_,
      [&](int i) { return buffer_[begin_ + i]; },
      [&](int i, double v) { buffer_[begin_ + i] = v; });
  if (newest) { // the next stand-in continues it; a prediction without it says nothing of the model
    pending_final_ = continue_series(end_ - begin_, observed_.data() + begin_,
                                     [&](int i) { return buffer_[begin_ + i]; });
    pending_from_standin_ = true;
  }
  return true;
}

bool OtpSsctPredictor::forecast(const std::vector<double> &times, ScalarForecast &out) {
  if (!predicted_ || times.empty())
    return false;
  const int steps = samples_ahead(t_, t_next_, times.back());
  const int W = window_length_;
  const VolterraStructure &s = *structure_;
  Eigen::VectorXd z;
  Eigen::RowVectorXd row(s.kernel_count());
  const auto map = [&](const Eigen::Ref<const Eigen::VectorXd> &series) {
    z = (series.array() - norm_.centre) / norm_.scale;
    s.features(z, static_cast<int>(z.size()) - 1, row);
    return norm_.centre + norm_.scale * row.dot(kernels_);
  };
  iterate_map(buffer_.segment(end_ - W, W), observed_.data() + (end_ - W), *pending_final_, steps,
              map, iterates_);
  out.mean.resize(times.size());
  out.variance.clear();
  for (std::size_t i = 0; i < times.size(); ++i)
    out.mean[i] = iterates_[samples_ahead(t_, t_next_, times[i]) - 1];
  return true;
}

std::vector<std::pair<std::string, double>> OtpSsctPredictor::counters() const {
  std::vector<std::pair<std::string, double>> c = {
      {"identifications", static_cast<double>(identifications_)},
      {"fallbacks", static_cast<double>(fallbacks_)},
      {"window", static_cast<double>(window_length_)}};
  if (structure_) {
    c.emplace_back("tau", structure_->delay());
    c.emplace_back("m", structure_->memory());
    c.emplace_back("kernels", structure_->kernel_count());
  }
  return c;
}

void register_otp_ssct(PredictorRegistry &registry) {
  const auto seed_into = [](OtpSsctOptions &o, std::uint64_t seed) { o.pso.seed = seed; };
  for (const bool exact : {false, true})
    registry.add(per_axis_type(
        exact ? "otp-ssct-wls" : "otp-ssct",
        exact ? "OTP-SSCT with the exact weighted least squares of its fitness"
              : "OTP-SSCT (Algorithm 1): Volterra model identified by a population search",
        OtpSsctOptions::parameters(),
        [exact](OtpSsctOptions o) -> std::unique_ptr<ScalarPredictor> {
          o.exact = exact;
          return std::make_unique<OtpSsctPredictor>(o);
        },
        +seed_into));
  registry.add(per_axis_type(
      "otp-ssct-robust",
      "OTP-SSCT's window and weights, the Volterra map fitted to increments by ridge (GCV), "
      "order and memory by AICc",
      RobustOtpSsctOptions::parameters(),
      [](const RobustOtpSsctOptions &o) -> std::unique_ptr<ScalarPredictor> {
        return std::make_unique<RobustOtpSsctPredictor>(o);
      }));
}

} // namespace chaostrack::predictor
