#pragma once
// Where the prediction region of one prediction came from, decided per
// prediction by the calibration (predictor/calibration) and kept by the run
// for its scores.
#include <cstdint>

namespace chaostrack::predictor {

enum class RegionSource : std::uint8_t {
  none,        // no region: none stated, and too few errors to calibrate one
  own,         // the predictor's own covariance
  calibrated,  // the calibrated region (none stated, or `calibrate:` asked)
  corrected,   // the calibrated region in place of an own one that proved overconfident
  whole_space, // the calibrated region is the whole space (ACI at alpha_t <= 0)
};

inline const char *to_string(RegionSource source) {
  switch (source) {
  case RegionSource::own:
    return "own";
  case RegionSource::calibrated:
    return "calibrated";
  case RegionSource::corrected:
    return "corrected";
  case RegionSource::whole_space:
    return "whole space";
  case RegionSource::none:
    break;
  }
  return "none";
}

} // namespace chaostrack::predictor
