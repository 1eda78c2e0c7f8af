# The ensemble room: predictors made of predictors (the online expert mixture).
chaostrack_add_library(
  ensemble
  SOURCES src/mixture.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS fmt::fmt)
