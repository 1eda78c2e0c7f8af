#pragma once
// What a predictor spec's `calibrate:` asks for: a prediction region from the
// predictor's own past errors (predictor/calibration, adaptive conformal
// inference), for any predictor. By default on where the predictor states no
// covariance of its own; `calibrate: {...}` puts it on for any, in place of
// its own; `calibrate: false` off.
#include <string>

namespace chaostrack::predictor {

struct CalibrationSpec {
  enum class Mode { automatic, always, never };
  Mode mode = Mode::automatic;
  double coverage = 0.95; // the region's target coverage 1 - alpha, in (0, 1)
  int window = 200;       // errors its shape and radius are taken over, >= 10
  // "quantile-tracking": the radius moved by gamma times the largest recent
  // score (the P part of conformal PID control, Angelopoulos, Candes and
  // Tibshirani 2023; bounded, with a long-run guarantee); "aci": the level
  // moved by `gamma` (Gibbs and Candes 2021, with its long-run guarantee,
  // but the whole space after a miss while alpha_t <= 0); "agaci": experts
  // over a grid of gammas aggregated by BOA on the pinball loss (Zaffran et
  // al. 2022; no guarantee, no gamma).
  std::string method = "quantile-tracking";
  double gamma = 0.1;
  // Throws ParameterError naming the key and the offending value.
  void validate() const;
  bool operator==(const CalibrationSpec &o) const {
    return mode == o.mode && coverage == o.coverage && window == o.window && method == o.method &&
           gamma == o.gamma;
  }
  bool operator!=(const CalibrationSpec &o) const { return !(*this == o); }
};

} // namespace chaostrack::predictor
