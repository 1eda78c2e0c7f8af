#pragma once
// Room analogues: forecasting by analogues (Lorenz 1969, "Atmospheric
// predictability as revealed by naturally occurring analogues"; Farmer and
// Sidorowich 1987, "Predicting chaotic time series", PRL 59; simplex
// projection, Sugihara and May 1990, Nature 344).
// The state at sample n is a delay embedding of the target's increments,
//   u_k = x(n - k s) - x(n - (k + 1) s),  k = 0..m-1  (m windows, skip s),
// so the windows are invariant to position; with `invariance: heading` each
// window is also rotated about the vertical (axes 0 and 1) so that its newest
// horizontal increment points along +x, and its futures are rotated back.
// The library holds past windows whose futures x(j + h) - x(j), h = 1..H (H
// the run's largest horizon), are already known; it grows online up to
// `library` windows (the oldest dropped, or the older half thinned). A
// prediction takes the K nearest windows (Euclidean, nanoflann's k-d tree),
// weights them by distance, and predicts every horizon directly from the
// neighbours' own futures at that horizon: nothing is iterated. The
// weighted spread of those futures is the covariance. A missing sample's
// stand-in is the last prediction; windows may hold stand-ins, but a future
// whose sample was missing is left out of that horizon's mean. Until K
// windows are known it extrapolates the least-squares velocity of the newest
// samples (counted as a fallback).
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"
#include "chaostrack/predictor/registry.hpp"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace chaostrack::predictor {

struct AnalogOptions {
  enum class Weighting { simplex, inverse, uniform };
  enum class Invariance { automatic, heading, position };
  enum class Forget { oldest, thin };
  // The defaults measured best on the real flights (predictor/README.md).
  int windows = 12;    // m, increments in the embedding
  int skip = 1;        // s, samples per increment
  int neighbours = 20; // K
  // simplex: exp(-d / d_nearest) (Sugihara and May); inverse: 1 / d; uniform.
  Weighting weighting = Weighting::simplex;
  // automatic: heading with 2 axes or more, position with one.
  Invariance invariance = Invariance::automatic;
  double decay = 0.8;  // the k-th newest increment weighs decay^k in the distance
  bool mirror = true;  // heading: each window also enters mirrored (y -> -y)
  int library = 10000; // the most windows kept (a mirrored one counts)
  Forget forget = Forget::oldest;
  // The spread of the neighbours' futures as the covariance: it is no error
  // covariance of their weighted mean (measured: it covers 0.5-0.65), so by
  // default none is stated and the run calibrates a region.
  bool spread = false;
  void validate() const;
  static const ParameterTable<AnalogOptions> &parameters();
};

class AnalogPredictor final : public Predictor {
public:
  // Throws ParameterError for a bad option; std::invalid_argument for a
  // dimension below 1, or heading invariance with fewer than 2 axes.
  AnalogPredictor(AnalogOptions options, int dimension);
  ~AnalogPredictor() override;
  AnalogPredictor(AnalogPredictor &&) noexcept;
  AnalogPredictor &operator=(AnalogPredictor &&) noexcept;
  // Keeps futures up to the run's largest horizon; late measurements delay
  // a window's entry into the library until none can change it.
  void prepare(const RunInfo &info) override;
  int dimension() const override { return dimension_; }
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  const Eigen::MatrixXd *covariance() const override;
  // Each time's own neighbours' futures; false beyond the largest horizon.
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  // Replaces a stand-in within the kept samples.
  bool insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) override;
  Counters counters() const override; // library, fallbacks, rebuilds

  int library_size() const;

private:
  struct Library;
  void push(const Eigen::Ref<const Eigen::VectorXd> &x, bool observed);
  // The embedding of the window ending at history column `end` (rotated),
  // and its rotation (cos, sin); false if the history is too short.
  bool embed(int end, Eigen::Ref<Eigen::VectorXd> features, double &c, double &s) const;
  // Each tier's newest window whose futures to the tier's horizon are known.
  void learn();
  void predict(); // each tier's neighbours and its lags' means and covariances
  // Tier i's lags (tiers_[i - 1], tiers_[i]] from its own library; false
  // (nothing set) with fewer than K analogues.
  bool predict_tier(std::size_t i);
  // The newest velocity, at lags [from, to].
  void extrapolate(int from, int to);

  AnalogOptions o_;
  int dimension_, features_ = 0, span_, horizon_ = 1, late_ = 0;
  bool heading_ = false;
  Eigen::MatrixXd history_; // dimension x capacity, samples [0, count_)
  std::vector<char> observed_;
  int count_ = 0;
  // One library per scored horizon (a tier): a window serves lags up to
  // tiers_[i] once its tiers_[i]-step future is known, so a lag's forecast
  // does not depend on the longer horizons asked for. libraries_[i] holds
  // the futures at lags (tiers_[i - 1], tiers_[i]].
  std::vector<int> tiers_;
  std::vector<std::unique_ptr<Library>> libraries_;
  Eigen::VectorXd query_, prediction_;
  Eigen::VectorXd window_, futures_, deviation_; // scratch of learn() and predict()
  Eigen::MatrixXd rotation_;
  std::vector<int> neighbour_index_; // the last query's, nearest first
  std::vector<double> neighbour_distance_;
  double cos_ = 1, sin_ = 0;
  Eigen::MatrixXd means_;                // dimension x horizon_: each lag's mean displacement
  std::vector<Eigen::MatrixXd> spreads_; // each lag's covariance
  bool predicted_ = false;
  long fallbacks_ = 0;
  double t_ = 0, t_next_ = 0;
};

void register_analogues(PredictorRegistry &registry);

} // namespace chaostrack::predictor
