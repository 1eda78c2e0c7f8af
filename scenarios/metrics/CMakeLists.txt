# The metrics room: accuracy and timing of any predictor's output.
chaostrack_add_library(
  metrics
  SOURCES src/metrics.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
