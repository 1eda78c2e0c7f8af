#pragma once
// The online predictor interface the runner drives: one sample at a time, a
// timestamped observation (possibly missing) in, the prediction of the next
// sample out. The paper predicts each coordinate independently, so scalar
// per-axis predictors compose into a multi-axis one.
#include <Eigen/Core>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace chaostrack::predictor {

// What a predictor counts while it runs (identifications, fallbacks,
// dictionary sizes, the embedding it chose...): one value per axis, or one.
using Counters = std::map<std::string, std::vector<double>>;

class ScalarPredictor {
public:
  virtual ~ScalarPredictor() = default;
  // Its counters, one value each.
  virtual std::vector<std::pair<std::string, double>> counters() const { return {}; }
  // Feeds the sample at time t (nullopt: missing) and returns the prediction
  // of the value at t_next > t, or nullopt while it cannot predict yet.
  virtual std::optional<double> step(double t, std::optional<double> value, double t_next) = 0;
};

class Predictor {
public:
  virtual ~Predictor() = default;
  virtual int dimension() const = 0;
  virtual Counters counters() const { return {}; }
  // `observation` holds dimension() values, meaningful only if `valid`.
  // Returns the prediction, owned by the predictor and valid until the next
  // call (so a step needs no allocation), or nullptr while it cannot predict.
  virtual const Eigen::VectorXd *step(double t,
                                      const Eigen::Ref<const Eigen::VectorXd> &observation,
                                      bool valid, double t_next) = 0;
};

// One scalar predictor per axis; predicts only once every axis does.
class PerAxisPredictor final : public Predictor {
public:
  explicit PerAxisPredictor(std::vector<std::unique_ptr<ScalarPredictor>> axes);
  int dimension() const override { return static_cast<int>(axes_.size()); }
  Counters counters() const override; // each axis's, in axis order
  const Eigen::VectorXd *step(double t, const Eigen::Ref<const Eigen::VectorXd> &observation,
                              bool valid, double t_next) override;

private:
  std::vector<std::unique_ptr<ScalarPredictor>> axes_;
  Eigen::VectorXd prediction_;
};

} // namespace chaostrack::predictor
