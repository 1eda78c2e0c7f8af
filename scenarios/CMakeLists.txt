add_subdirectory(metrics) # chaostrack::metrics

chaostrack_add_library(
  scenarios
  SOURCES src/yaml_reader.cpp src/scenario_load.cpp src/scenario_save.cpp src/recorded_track.cpp
          src/flight_logs.cpp
          src/runner.cpp src/run_outputs.cpp src/expectations.cpp src/expectations_load.cpp src/identification_experiment.cpp
          src/comparison_experiment.cpp src/sweep_load.cpp src/sweep_run.cpp src/sweep_eta.cpp
          src/sweep_results.cpp src/sweep_summary.cpp src/tuning.cpp src/tuning_objective.cpp
          src/tuning_outputs.cpp src/tuning_cache.cpp src/ngrc_experiment.cpp
  PUBLIC_DEPS chaostrack::sim chaostrack::factory chaostrack::identification chaostrack::metrics nlohmann_json::nlohmann_json
  PRIVATE_DEPS chaostrack::calibration chaostrack::reservoir yaml-cpp fmt::fmt TBB::tbb NLopt::nlopt)

# The shipped scenarios, for `chaostrack run` with no scenario and for tests.
install(DIRECTORY shipped/ DESTINATION ${CMAKE_INSTALL_DATADIR}/chaostrack/scenarios)
