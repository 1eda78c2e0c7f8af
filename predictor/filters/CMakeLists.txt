# The filters room: persistence, CV and CA Kalman filters, the IMM.
chaostrack_add_library(
  filters
  SOURCES src/kalman.cpp src/singer.cpp src/imm.cpp src/imm_models.cpp src/polar_ekf.cpp src/register_filters.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS fmt::fmt)
