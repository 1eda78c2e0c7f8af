# The scenario file: the YAML reader, load and save, units at the boundary,
# the expectations and seed lists a file declares.
chaostrack_add_library(
  scenario_file
  SOURCES src/yaml_reader.cpp src/scenario_load.cpp src/source_load.cpp src/predictor_load.cpp
          src/scenario_save.cpp src/expectations_load.cpp
          src/expectation_metrics.cpp src/seed_list.cpp src/flight_variation.cpp src/tracking_load.cpp
  PUBLIC_DEPS chaostrack::sim chaostrack::factory chaostrack::metrics chaostrack::tracking yaml-cpp
  PRIVATE_DEPS fmt::fmt)
