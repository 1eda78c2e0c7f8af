# The filters room: persistence, CV and CA Kalman filters, the IMM.
chaostrack_add_library(
  filters
  SOURCES src/kalman.cpp src/singer.cpp src/imm.cpp src/imm_models.cpp src/radar_models.cpp src/radar_filter.cpp src/particle_filter.cpp src/register_filters.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS fmt::fmt)
