# Expectations: the bounds a file declares, judged on a run, a comparison
# experiment or a sweep.
chaostrack_add_library(
  expectations
  SOURCES src/expectations.cpp
  PUBLIC_DEPS chaostrack::scenario_file nlohmann_json::nlohmann_json
  PRIVATE_DEPS chaostrack::run chaostrack::sweeps chaostrack::experiments chaostrack::metrics
               fmt::fmt)
