# Sweeps: a grid of cases over scenarios, settings and sensor sigmas; load,
# run (parallel, resumable, shardable), results, summary, ETA.
chaostrack_add_library(
  sweeps
  SOURCES src/sweep_load.cpp src/sweep_run.cpp src/sweep_shards.cpp src/sweep_eta.cpp src/sweep_results.cpp
          src/sweep_summary.cpp
  PUBLIC_DEPS chaostrack::run
  PRIVATE_DEPS fmt::fmt TBB::tbb)
