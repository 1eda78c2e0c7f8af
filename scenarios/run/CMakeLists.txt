# The run: the series (truth and measurements), the delivery of late
# measurements, the online loop in its phases, its outputs, and the tuning a
# predictor's `tune:` asks for before it.
chaostrack_add_library(
  run
  SOURCES src/series.cpp src/delivery.cpp src/runner.cpp src/scoring.cpp src/run_outputs.cpp
          src/suite_summary.cpp src/tuning.cpp src/tuning_objective.cpp src/tuning_outputs.cpp
          src/tuning_cache.cpp src/tracking_scans.cpp src/tracking_run.cpp src/tracking_scoring.cpp
          src/tracking_outputs.cpp
  PUBLIC_DEPS chaostrack::scenario_file chaostrack::metrics chaostrack::sim chaostrack::tracks nlohmann_json::nlohmann_json
  PRIVATE_DEPS chaostrack::calibration chaostrack::tracking fmt::fmt TBB::tbb NLopt::nlopt)
