#include "chaostrack/predictor/analogues/analog.hpp"
#include "chaostrack/predictor/otp_ssct/window_support.hpp"

#include "analogue_library.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace chaostrack::predictor {

const ParameterTable<AnalogOptions> &AnalogOptions::parameters() {
  using O = AnalogOptions;
  static const auto table =
      ParameterTable<O>()
          .add(
              "windows", [](O &o) -> int & { return o.windows; }, Range::between(1, 100), "",
              "m, increments in the delay embedding")
          .add(
              "skip", [](O &o) -> int & { return o.skip; }, Range::between(1, 100), "samples",
              "s, samples per increment")
          .add(
              "neighbours", [](O &o) -> int & { return o.neighbours; }, Range::between(1, 1000), "",
              "K, the nearest windows a prediction averages")
          .choice(
              "weighting", {"simplex", "inverse", "uniform"},
              [](const O &o) {
                return std::string(o.weighting == Weighting::simplex   ? "simplex"
                                   : o.weighting == Weighting::inverse ? "inverse"
                                                                       : "uniform");
              },
              [](O &o, const std::string &v) {
                o.weighting = v == "simplex"   ? Weighting::simplex
                              : v == "inverse" ? Weighting::inverse
                                               : Weighting::uniform;
              },
              "neighbour weights: exp(-d / d_nearest) (simplex projection), 1 / d, or equal")
          .choice(
              "invariance", {"auto", "heading", "position"},
              [](const O &o) {
                return std::string(o.invariance == Invariance::automatic ? "auto"
                                   : o.invariance == Invariance::heading ? "heading"
                                                                         : "position");
              },
              [](O &o, const std::string &v) {
                o.invariance = v == "auto"      ? Invariance::automatic
                               : v == "heading" ? Invariance::heading
                                                : Invariance::position;
              },
              "windows compared up to position (increments), and heading (rotated about the "
              "vertical); auto: heading with 2 axes or more")
          .add(
              "decay", [](O &o) -> double & { return o.decay; }, Range::open(0, 1.0000001), "",
              "the k-th newest increment's weight in the distance is decay^k")
          .add(
              "mirror", [](O &o) -> bool & { return o.mirror; }, Range::any(), "",
              "heading: each window also enters mirrored (a left turn as a right one)")
          .add(
              "library", [](O &o) -> int & { return o.library; }, Range::between(1, 1000000),
              "windows", "the most windows kept")
          .choice(
              "forget", {"oldest", "thin"},
              [](const O &o) {
                return std::string(o.forget == Forget::oldest ? "oldest" : "thin");
              },
              [](O &o, const std::string &v) {
                o.forget = v == "oldest" ? Forget::oldest : Forget::thin;
              },
              "when the library is full: drop the oldest window, or every other of the older "
              "half")
          .add(
              "spread", [](O &o) -> bool & { return o.spread; }, Range::any(), "",
              "state the neighbours' futures' spread as the covariance (no error covariance of "
              "their weighted mean: it covers 0.5-0.65); false: none, the run calibrates one");
  return table;
}

void AnalogOptions::validate() const {
  parameters().check(*this);
  if (neighbours > library)
    throw ParameterError("neighbours", fmt::format("neighbours {} exceeds the library's {} windows",
                                                   neighbours, library));
}

AnalogPredictor::AnalogPredictor(AnalogOptions options, int dimension)
    : o_(options), dimension_(dimension) {
  o_.validate();
  if (dimension < 1)
    throw std::invalid_argument(fmt::format("analog: dimension {} must be at least 1", dimension));
  if (o_.invariance == AnalogOptions::Invariance::heading && dimension < 2)
    throw std::invalid_argument(fmt::format(
        "analog: invariance heading needs 2 axes or more (x, y), the source has {}", dimension));
  heading_ = o_.invariance == AnalogOptions::Invariance::heading ||
             (o_.invariance == AnalogOptions::Invariance::automatic && dimension >= 2);
  span_ = o_.windows * o_.skip;
  features_ = dimension_ * o_.windows;
  query_.resize(features_);
  prediction_.resize(dimension_);
  prepare(RunInfo{});
}

AnalogPredictor::~AnalogPredictor() = default;
AnalogPredictor::AnalogPredictor(AnalogPredictor &&) noexcept = default;
AnalogPredictor &AnalogPredictor::operator=(AnalogPredictor &&) noexcept = default;

void AnalogPredictor::prepare(const RunInfo &info) {
  tiers_.clear();
  for (int h : info.horizons)
    if (h >= 1 && (tiers_.empty() || h > tiers_.back()))
      tiers_.push_back(h);
  if (tiers_.empty())
    tiers_ = {1};
  horizon_ = tiers_.back();
  late_ = std::max(0, info.late_samples);
  // The libraries' columns (windows and their futures) stay within 1 GiB.
  const double columns = o_.library + pending_limit(o_.library) + 2;
  const double bytes = 8.0 * columns *
                       (static_cast<double>(features_) * static_cast<double>(tiers_.size()) +
                        static_cast<double>(dimension_) * horizon_);
  if (bytes > 1024.0 * 1024 * 1024)
    throw std::invalid_argument(fmt::format(
        "analog: {} libraries of {} windows with futures to {} samples ahead need {:.1f} GiB "
        "(at most 1): lower library, the largest horizon or the number of horizons",
        tiers_.size(), o_.library, horizon_, bytes / (1024.0 * 1024 * 1024)));
  // Kept samples: a window, its futures, and the late ones that may still change.
  const int keep = span_ + horizon_ + late_ + 2;
  history_.setZero(dimension_, 2 * keep);
  observed_.assign(static_cast<std::size_t>(history_.cols()), 0);
  count_ = 0;
  libraries_.clear();
  for (std::size_t i = 0; i < tiers_.size(); ++i)
    libraries_.push_back(std::make_unique<Library>(
        features_, dimension_ * (tiers_[i] - (i == 0 ? 0 : tiers_[i - 1])),
        o_.library + pending_limit(o_.library) + 2));
  means_.setZero(dimension_, horizon_);
  spreads_.assign(static_cast<std::size_t>(horizon_),
                  Eigen::MatrixXd::Zero(dimension_, dimension_));
  predicted_ = false;
  fallbacks_ = 0;
}

int AnalogPredictor::library_size() const { return libraries_.front()->live; }

void AnalogPredictor::push(const Eigen::Ref<const Eigen::VectorXd> &x, bool observed) {
  if (count_ == history_.cols()) { // keep the newest half
    const auto half = history_.cols() / 2;
    history_.leftCols(half) = history_.rightCols(half).eval();
    std::copy(observed_.begin() + half, observed_.end(), observed_.begin());
    count_ = static_cast<int>(half);
  }
  history_.col(count_) = x;
  observed_[static_cast<std::size_t>(count_++)] = observed ? 1 : 0;
}

bool AnalogPredictor::embed(int end, Eigen::Ref<Eigen::VectorXd> features, double &c,
                            double &s) const {
  if (end - span_ < 0)
    return false;
  for (int k = 0; k < o_.windows; ++k)
    features.segment(k * dimension_, dimension_) =
        history_.col(end - k * o_.skip) - history_.col(end - (k + 1) * o_.skip);
  c = 1, s = 0;
  if (heading_) {
    // The newest increment with a horizontal heading (a hover has none).
    // (A chord over more samples is less noisy but measured worse: the
    // newest increment says most about where the target turns next.)
    for (int k = 0; k < o_.windows; ++k) {
      const double x = features[k * dimension_], y = features[k * dimension_ + 1];
      const double r = std::hypot(x, y);
      if (r > 1e-9) {
        c = x / r, s = y / r;
        break;
      }
    }
    for (int k = 0; k < o_.windows; ++k) { // rotate by -heading: newest along +x
      double &x = features[k * dimension_], &y = features[k * dimension_ + 1];
      const double rx = c * x + s * y, ry = -s * x + c * y;
      x = rx, y = ry;
    }
  }
  if (o_.decay != 1.0)
    for (int k = 1; k < o_.windows; ++k)
      features.segment(k * dimension_, dimension_) *= std::pow(o_.decay, k);
  return true;
}

void AnalogPredictor::learn() {
  // The window ending at j enters tier i's library once its futures to
  // tiers_[i] are known and no late measurement can change them. Its
  // features may hold stand-ins (the predictor's own predictions for missing
  // samples); a future whose sample or anchor was missing is NaN, and that
  // neighbour sits out that lag.
  Eigen::VectorXd &features = window_, &futures = futures_;
  features.resize(features_);
  for (std::size_t i = 0; i < tiers_.size(); ++i) {
    const int top = tiers_[i], first = i == 0 ? 1 : tiers_[i - 1] + 1;
    const int j = count_ - 1 - top - late_;
    if (j - span_ < 0 || !observed_[static_cast<std::size_t>(j)])
      continue;
    double c, s;
    if (!embed(j, features, c, s) || !features.allFinite())
      continue; // a stand-in from before the first measurement
    futures.resize(dimension_ * (top - first + 1));
    for (int h = first; h <= top; ++h) {
      Eigen::Ref<Eigen::VectorXd> d = futures.segment((h - first) * dimension_, dimension_);
      if (!observed_[static_cast<std::size_t>(j + h)]) {
        d.setConstant(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      d = history_.col(j + h) - history_.col(j);
      if (heading_) {
        const double rx = c * d[0] + s * d[1], ry = -s * d[0] + c * d[1];
        d[0] = rx, d[1] = ry;
      }
    }
    Library &library = *libraries_[i];
    library.add(features, futures, o_.library, o_.forget);
    if (o_.mirror && heading_) { // the same window flown the other way round
      for (int k = 0; k < o_.windows; ++k)
        features[k * dimension_ + 1] = -features[k * dimension_ + 1];
      for (int h = 0; h <= top - first; ++h)
        futures[h * dimension_ + 1] = -futures[h * dimension_ + 1];
      library.add(features, futures, o_.library, o_.forget);
    }
  }
}

void AnalogPredictor::extrapolate(int from, int to) {
  // Too few analogues: the least-squares velocity of the newest observed
  // samples (a single increment would carry twice the noise), extrapolated
  // from the newest sample, with its own spread as the covariance.
  Eigen::VectorXd v(dimension_);
  for (int a = 0; a < dimension_; ++a) {
    int newest = 0;
    v[a] = newest_slope(
        count_, observed_.data(), [&](int i) { return history_(a, i); }, newest);
  }
  for (int h = from; h <= to; ++h) {
    means_.col(h - 1) = h * v;
    spreads_[static_cast<std::size_t>(h - 1)] =
        Eigen::MatrixXd::Identity(dimension_, dimension_) * (h * v.squaredNorm() + 1e-12);
  }
}

bool AnalogPredictor::predict_tier(std::size_t tier) {
  const Library &library = *libraries_[tier];
  const int first = tier == 0 ? 1 : tiers_[tier - 1] + 1, top = tiers_[tier];
  std::vector<int> &index = neighbour_index_;
  std::vector<double> &distance = neighbour_distance_;
  library.nearest(query_, o_.neighbours, index, distance);
  if (static_cast<int>(index.size()) < o_.neighbours)
    return false;
  const int K = o_.neighbours;
  Eigen::VectorXd w(K);
  const double nearest = std::sqrt(distance[0]);
  for (int i = 0; i < K; ++i) {
    const double d = std::sqrt(distance[static_cast<std::size_t>(i)]);
    switch (o_.weighting) {
    case AnalogOptions::Weighting::simplex:
      w[i] = nearest > 0 ? std::exp(-d / nearest) : (d == 0 ? 1.0 : 0.0);
      break;
    case AnalogOptions::Weighting::inverse:
      w[i] = nearest > 0 ? 1.0 / d : (d == 0 ? 1.0 : 0.0);
      break;
    case AnalogOptions::Weighting::uniform:
      w[i] = 1.0;
      break;
    }
  }
  for (int h = first; h <= top; ++h) {
    // The neighbours whose future at h was measured, their weights renormalised.
    const auto future = [&](int i) {
      return library.D.col(index[static_cast<std::size_t>(i)])
          .segment((h - first) * dimension_, dimension_);
    };
    double total = 0, squares = 0;
    auto mean = means_.col(h - 1);
    mean.setZero();
    for (int i = 0; i < K; ++i) {
      const auto d = future(i);
      if (std::isnan(d[0]))
        continue;
      mean += w[i] * d;
      total += w[i];
      squares += w[i] * w[i];
    }
    Eigen::MatrixXd &S = spreads_[static_cast<std::size_t>(h - 1)];
    if (!(total > 0)) {
      means_.col(h - 1).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    mean /= total;
    S.setZero();
    for (int i = 0; i < K; ++i) {
      const auto d = future(i);
      if (std::isnan(d[0]))
        continue;
      deviation_ = d - mean;
      S.noalias() += (w[i] / total) * deviation_ * deviation_.transpose();
    }
    // The weighted spread, unbiased for reliability weights: / (1 - sum w^2).
    const double effective = 1.0 - squares / (total * total);
    if (effective > 1e-12)
      S /= effective;
    S.diagonal().array() += 1e-12 * (1.0 + mean.squaredNorm()); // never singular
  }
  if (heading_) { // back to the world frame: the mean by R, the spread R S R^T
    rotation_.setIdentity(dimension_, dimension_);
    rotation_(0, 0) = cos_, rotation_(0, 1) = -sin_, rotation_(1, 0) = sin_, rotation_(1, 1) = cos_;
    for (int h = first; h <= top; ++h) {
      auto m = means_.col(h - 1);
      if (std::isnan(m[0]))
        continue;
      const double x = cos_ * m[0] - sin_ * m[1], y = sin_ * m[0] + cos_ * m[1];
      m[0] = x, m[1] = y;
      Eigen::MatrixXd &S = spreads_[static_cast<std::size_t>(h - 1)];
      S = (rotation_ * S * rotation_.transpose()).eval();
    }
  }
  return true;
}

void AnalogPredictor::predict() {
  const int n = count_ - 1;
  predicted_ = history_.col(n).allFinite();
  if (!predicted_)
    return;                                                   // nothing measured yet
  if (!embed(n, query_, cos_, sin_) || !query_.allFinite()) { // a window not seen yet
    extrapolate(1, horizon_);
    ++fallbacks_;
    prediction_ = history_.col(n) + means_.col(0);
    return;
  }
  for (std::size_t i = 0; i < tiers_.size(); ++i)
    if (!predict_tier(i)) { // too few analogues yet: counted by the first tier
      extrapolate(i == 0 ? 1 : tiers_[i - 1] + 1, tiers_[i]);
      fallbacks_ += i == 0 ? 1 : 0;
    }
  // A lag no neighbour has a measured future for: extrapolated (rare).
  for (int h = 1; h <= horizon_; ++h)
    if (std::isnan(means_(0, h - 1)))
      extrapolate(h, h);
  prediction_ = history_.col(n) + means_.col(0);
}

const Eigen::VectorXd *AnalogPredictor::step(double t,
                                             const Eigen::Ref<const Eigen::VectorXd> &observation,
                                             bool valid, double t_next) {
  t_ = t;
  t_next_ = t_next;
  const bool observed = valid && observation.allFinite();
  // A missing sample's stand-in is the last prediction, or the last sample;
  // before any, NaN (a late measurement may still fill it in).
  push(observed     ? Eigen::VectorXd(observation)
       : predicted_ ? Eigen::VectorXd(prediction_)
       : count_ > 0 ? Eigen::VectorXd(history_.col(count_ - 1))
                    : Eigen::VectorXd::Constant(dimension_, std::nan("")),
       observed);
  learn();
  predict();
  return predicted_ ? &prediction_ : nullptr;
}

const Eigen::MatrixXd *AnalogPredictor::covariance() const {
  return predicted_ && o_.spread ? &spreads_[0] : nullptr;
}

bool AnalogPredictor::forecast(const std::vector<double> &times, Forecast &out) {
  if (!predicted_ || times.empty() || samples_ahead(t_, t_next_, times.back()) > horizon_)
    return false;
  const auto T = static_cast<Eigen::Index>(times.size());
  out.mean.resize(dimension_, T);
  out.covariance.resize(o_.spread ? times.size() : 0);
  for (Eigen::Index j = 0; j < T; ++j) {
    const int h = samples_ahead(t_, t_next_, times[static_cast<std::size_t>(j)]);
    out.mean.col(j) = history_.col(count_ - 1) + means_.col(h - 1);
    if (o_.spread)
      out.covariance[static_cast<std::size_t>(j)] = spreads_[static_cast<std::size_t>(h - 1)];
  }
  return true;
}

bool AnalogPredictor::insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) {
  if (count_ == 0 || !observation.allFinite())
    return false;
  const std::optional<int> offset = late_offset(t_, t_next_, t);
  if (!offset)
    return false;
  const int at = count_ - 1 - *offset;
  if (at < 0 || observed_[static_cast<std::size_t>(at)])
    return false;
  history_.col(at) = observation;
  observed_[static_cast<std::size_t>(at)] = 1;
  for (int a = 0; a < dimension_; ++a) // the stand-ins beside it follow it
    refill_standins(
        at, count_, observed_.data(), [&](int i) { return history_(a, i); },
        [&](int i, double v) { history_(a, i) = v; });
  predict(); // from the series as it now is; the library takes it when it is due
  return true;
}

Counters AnalogPredictor::counters() const {
  long rebuilds = 0;
  for (const auto &l : libraries_)
    rebuilds += l->rebuilds;
  return {{"library", {static_cast<double>(libraries_.front()->live)}},
          {"fallbacks", {static_cast<double>(fallbacks_)}},
          {"rebuilds", {static_cast<double>(rebuilds)}}};
}

void register_analogues(PredictorRegistry &registry) {
  registry.add(whole_type("analog",
                          "Forecasting by analogues: the K nearest past windows of increments "
                          "(k-d tree), every horizon from their own futures",
                          AnalogOptions::parameters(),
                          [](const AnalogOptions &o, int axes) -> std::unique_ptr<Predictor> {
                            return std::make_unique<AnalogPredictor>(o, axes);
                          }));
}

} // namespace chaostrack::predictor
