# The calibration room: prediction regions whose coverage is guaranteed from
# a predictor's own past errors (adaptive conformal inference).
chaostrack_add_library(
  calibration
  SOURCES src/adaptive_conformal.cpp src/calibrated_predictor.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS fmt::fmt Boost::headers)
