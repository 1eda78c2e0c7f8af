# The analogues room: forecasting by analogues (nanoflann's k-d tree).
chaostrack_add_library(
  analogues
  SOURCES src/analog.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS chaostrack::otp_ssct nanoflann::nanoflann fmt::fmt)
