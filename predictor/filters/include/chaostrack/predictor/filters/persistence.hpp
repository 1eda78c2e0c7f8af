#pragma once
// Room filters: the reference predictors a tracking engineer uses (persistence, Kalman, IMM).
// Persistence, and the registration of the room's types.
#include "chaostrack/predictor/predictor.hpp"
#include "chaostrack/predictor/registry.hpp"

#include <optional>

namespace chaostrack::predictor {

// next = last valid value, at every horizon; no variance.
class PersistencePredictor final : public ScalarPredictor {
public:
  std::optional<double> step(double t, std::optional<double> value, double t_next) override;
  bool forecast(const std::vector<double> &times, ScalarForecast &out) override;
  bool insert(double t, double value) override;

private:
  std::optional<double> last_;
  double last_t_ = 0; // of last_
};

// persistence, cv-kalman, ca-kalman, imm.
void register_filters(PredictorRegistry &registry);

} // namespace chaostrack::predictor
