add_executable(chaostrack main.cpp simulate_command.cpp run_command.cpp experiment_command.cpp
                          sweep_command.cpp
                          predictors_command.cpp compare_command.cpp ci_outputs.cpp
                          shipped_directory.cpp python_files.cpp tune_command.cpp)
target_link_libraries(chaostrack PRIVATE chaostrack::render chaostrack::report chaostrack::scenarios chaostrack::sim
                                         Boost::program_options
                                         fmt::fmt)
# The absolute paths in one file only: a compiler cache then serves the rest
# of the CLI to a clone at another path.
set_property(
  SOURCE shipped_directory.cpp
  PROPERTY COMPILE_DEFINITIONS CHAOSTRACK_SOURCE_SCENARIOS="${PROJECT_SOURCE_DIR}/scenarios/shipped"
           CHAOSTRACK_INSTALLED_SCENARIOS="${CMAKE_INSTALL_FULL_DATADIR}/chaostrack/scenarios")
# MPI is optional: without it `chaostrack sweep` runs threads and shards only.
if(CHAOSTRACK_WITH_MPI AND MPI_CXX_FOUND)
  target_link_libraries(chaostrack PRIVATE MPI::MPI_CXX)
  target_compile_definitions(chaostrack PRIVATE CHAOSTRACK_HAVE_MPI)
endif()
# --python FILE.py: the interpreter embedded where the Python module is built.
if(TARGET chaostrack::python_embedded)
  target_link_libraries(chaostrack PRIVATE chaostrack::python_embedded)
  set_property(SOURCE python_files.cpp APPEND PROPERTY COMPILE_DEFINITIONS
                                                       CHAOSTRACK_HAVE_EMBEDDED_PYTHON)
endif()
chaostrack_configure_target(chaostrack)
# Plugins (chaostrack::plugin) use the predictor interface and registry of this
# executable: its symbols are exported (-rdynamic).
set_target_properties(chaostrack PROPERTIES ENABLE_EXPORTS ON)
install(TARGETS chaostrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
