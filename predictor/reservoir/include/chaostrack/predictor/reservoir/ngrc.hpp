#pragma once
// Room reservoir: next-generation reservoir computing.
// NG-RC (Gauthier, Bollt, Griffith and Barbosa, Nat. Commun. 12, 5564, 2021):
// the feature vector of sample n is a constant, the k delayed states
// X(n) = [x(n), x(n - s), ..., x(n - (k - 1) s)] (all axes: the linear part)
// and the unique monomials of degree 2..degree of the linear part; the
// increment x(n + 1) - x(n) = W feature(n) (their Eq. 5, an Euler-like step)
// is learnt by ridge regression (their Eq. 4) with the paper's defaults k 2,
// s 1, degree 2, ridge 2.5e-6.
// Online, W is refitted at every step on the newest `window` samples. The
// window is centred on its mean per axis and scaled by its largest deviation
// (one scale for all axes, so directions keep their lengths), so the ridge
// acts on O(1) features whatever the units (the paper's Lorenz states are
// O(10)). Rows touching a missing sample (whose stand-in is the last
// prediction) are left out while 5 remain. A horizon h > 1 is, with
// `forecast: iterated`, the map iterated on its own predictions, each iterate
// guarded per axis as the window predictors'; with `forecast: direct`
// (default), its own ridge on the same features with the target
// x(n + h) - x(n), fitted on the window's rows whose h-ahead sample it holds
// (the rows differ per horizon, so one factorisation per horizon, shared by
// the axes; the ridge chosen per horizon and axis by the same criterion). Nothing is fed back,
// so an unstable map cannot blow up along the horizon. No variance.
#include "chaostrack/predictor/identification/ridge.hpp"
#include "chaostrack/predictor/parameter_table.hpp"
#include "chaostrack/predictor/predictor.hpp"
#include "chaostrack/predictor/registry.hpp"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace chaostrack::predictor {

struct NgrcOptions {
  int delays = 2;        // k
  int skip = 1;          // s, samples between delayed states
  int degree = 2;        // the largest monomial degree (1: linear)
  double ridge = 2.5e-6; // lambda, on the normalised features (criterion fixed)
  RidgeCriterion criterion = RidgeCriterion::fixed;
  int window = 100; // training samples
  // direct by default: measured better on the shipped runs (geometric mean of
  // the ratios 0.88 over horizons 5, 10, 25), worse on two of the real flights.
  using Forecast = MultiHorizonFit;
  Forecast forecast = Forecast::direct;
  void validate() const;
  static const ParameterTable<NgrcOptions> &parameters();
};

class NgrcPredictor final : public Predictor {
public:
  NgrcPredictor(NgrcOptions options, int dimension);
  int dimension() const override { return dimension_; }
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;
  Counters counters() const override; // fits, fallbacks, features, direct_fits
  bool forecast(const std::vector<double> &times, Forecast &out) override;
  // Into the kept history (as WindowHistory::insert): the next fit sees it.
  bool insert(double t, const Eigen::Ref<const Eigen::VectorXd> &observation) override;

  int feature_count() const { return features_; }
  const Eigen::MatrixXd &weights() const { return W_; } // features x dimension

  // The feature vector of column n of `z` (dimension x samples), n >= (k - 1) s.
  void features(const Eigen::Ref<const Eigen::MatrixXd> &z, int n,
                Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) const;

private:
  void push(const Eigen::Ref<const Eigen::VectorXd> &x, bool observed);
  void fit_and_predict();
  // The next sample after column `last` of the normalised z, guarded per axis
  // against `raw` (the same samples in metres) with its observed flags.
  Eigen::VectorXd next_of(const Eigen::Ref<const Eigen::MatrixXd> &z, int last) const;
  // The window's rows (features of z_ into X, the increment `ahead` samples
  // on into Y, both grown if short) whose inputs and target were measured,
  // while 5 remain, else every row; returns their count.
  int build_rows(int ahead, Eigen::MatrixXd &X, Eigen::MatrixXd &Y) const;
  // Direct fits for every horizon of `steps` (samples ahead, ascending, > 1)
  // into direct_ (dimension x steps.size()); false with too few rows.
  bool direct(const std::vector<int> &steps);

  NgrcOptions o_;
  int dimension_, features_ = 0, span_ = 0;
  std::vector<std::vector<int>> monomials_; // indices into the linear part
  Eigen::MatrixXd history_;                 // dimension x capacity, samples [0, count_)
  std::vector<char> observed_;
  int count_ = 0;
  Eigen::VectorXd prediction_, centre_;
  bool has_prediction_ = false, predicted_ = false;
  Eigen::MatrixXd X_, Y_, W_, z_, A_;
  double scale_ = 1.0;
  RidgeRegression regression_;
  RidgeFit fit_;
  mutable Eigen::RowVectorXd row_;
  mutable Eigen::VectorXd linear_;
  Eigen::MatrixXd direct_, Xd_, Yd_, direct_weights_; // the direct fits' rows and weights
  long fits_ = 0, direct_fits_ = 0;
  int fallbacks_ = 0;
  double t_ = 0, t_next_ = 0;
};

void register_reservoir(PredictorRegistry &registry);

} // namespace chaostrack::predictor
