# Experiments: comparison experiments over runs (the paper's Tables 3 and 4),
# identification (Table 1), and NG-RC as published.
chaostrack_add_library(
  experiments
  SOURCES src/comparison_experiment.cpp src/comparison_report.cpp src/identification_experiment.cpp
          src/ngrc_experiment.cpp
  PUBLIC_DEPS chaostrack::run chaostrack::identification
  PRIVATE_DEPS chaostrack::reservoir fmt::fmt TBB::tbb)
