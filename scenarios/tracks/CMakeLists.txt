# Recorded tracks: CSV, IGC and GPX readers, resampling, local frames.
chaostrack_add_library(
  tracks
  SOURCES src/recorded_track.cpp src/flight_logs.cpp src/detections.cpp
  PUBLIC_DEPS chaostrack::scenario_file Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
