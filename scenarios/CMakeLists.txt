# The scenarios library in rooms (README.md), data flowing one way: the file
# format, the tracks it may name, the run, then sweeps and experiments of
# runs, and expectations judged on any of them.
add_subdirectory(metrics)      # chaostrack::metrics
add_subdirectory(file)         # chaostrack::scenario_file
add_subdirectory(tracks)       # chaostrack::tracks
add_subdirectory(run)          # chaostrack::run
add_subdirectory(sweeps)       # chaostrack::sweeps
add_subdirectory(experiments)  # chaostrack::experiments
add_subdirectory(expectations) # chaostrack::expectations

# Every room at once, for programs that load and run scenarios.
add_library(chaostrack_scenarios INTERFACE)
add_library(chaostrack::scenarios ALIAS chaostrack_scenarios)
set_target_properties(chaostrack_scenarios PROPERTIES EXPORT_NAME scenarios)
target_link_libraries(
  chaostrack_scenarios INTERFACE chaostrack::scenario_file chaostrack::tracks chaostrack::run
                                 chaostrack::sweeps chaostrack::experiments chaostrack::expectations)
install(TARGETS chaostrack_scenarios EXPORT chaostrackTargets)

# The shipped scenarios, for `chaostrack run` with no scenario and for tests.
install(DIRECTORY shipped/ DESTINATION ${CMAKE_INSTALL_DATADIR}/chaostrack/scenarios)
