#pragma once
// Kalata's alpha-beta filter per axis, a user's own predictor: x+ = x + a r,
// v+ = v + b r / dt with the residual r = z - (x + v dt); predicts x + v dt.
// Used by the consumer example and by the registry's tests.
#include <chaostrack/predictor/predictor.hpp>

#include <optional>

namespace consumer {
class AlphaBeta final : public chaostrack::predictor::ScalarPredictor {
public:
  AlphaBeta(double alpha, double beta) : a_(alpha), b_(beta) {}
  std::optional<double> step(double t, std::optional<double> z, double t_next) override {
    if (!started_) {
      if (!z)
        return std::nullopt;
      x_ = *z, t_ = t, started_ = true;
      return x_;
    }
    const double dt = t - t_;
    x_ += v_ * dt;
    if (z) {
      const double r = *z - x_;
      x_ += a_ * r;
      v_ += dt > 0 ? b_ * r / dt : 0;
    }
    t_ = t;
    return x_ + v_ * (t_next - t);
  }

private:
  double a_, b_, x_ = 0, v_ = 0, t_ = 0;
  bool started_ = false;
};

} // namespace consumer
