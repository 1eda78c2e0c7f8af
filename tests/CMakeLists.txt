if(CHAOSTRACK_BUILD_TESTS)
  find_package(GTest REQUIRED CONFIG)
  include(GoogleTest)
  # One test file per module, in folders that follow the rooms.
  add_executable(
    chaostrack_tests
    sim/test_cvode_integrator.cpp sim/test_erk_integrator.cpp sim/test_sundials_integrators.cpp
    sim/test_simulator.cpp sim/test_maneuver.cpp sim/test_sensor.cpp sim/test_radar.cpp
    sim/test_clutter.cpp tracking/test_association.cpp tracking/test_pda.cpp
    tracking/test_jpda.cpp tracking/test_tracker.cpp
    sim/test_schedule_spec.cpp sim/test_csv_output.cpp sim/test_kinematic.cpp sim/test_units.cpp
    sim/test_waypoints.cpp
    predictor/test_parameter_table.cpp predictor/test_seeds.cpp predictor/test_factory.cpp
    predictor/test_conformance.cpp predictor/test_registry.cpp
    filters/test_kalman.cpp filters/test_singer.cpp filters/test_imm.cpp filters/test_radar_filter.cpp
    filters/test_refiltering.cpp
    identification/test_volterra.cpp identification/test_identification.cpp
    identification/test_initial_population.cpp identification/test_particle_swarm.cpp
    identification/test_population_search.cpp identification/test_ridge.cpp
    otp_ssct/test_embedding.cpp otp_ssct/test_dynamic_split_window.cpp
    otp_ssct/test_spatiotemporal.cpp otp_ssct/test_otp_ssct.cpp otp_ssct/test_robust_otp_ssct.cpp
    otp_ssct/test_window_support.cpp
    predictor/test_online_aggregation.cpp learners/test_windowed_regression.cpp reservoir/test_ngrc.cpp analogues/test_analog.cpp ensemble/test_mixture.cpp calibration/test_adaptive_conformal.cpp calibration/test_calibrated_predictor.cpp
    metrics/test_metrics.cpp metrics/test_consistency.cpp metrics/test_diebold_mariano.cpp
    metrics/test_seed_tests.cpp metrics/test_gospa.cpp
    scenarios/file/test_scenario.cpp scenarios/file/test_flight_variation.cpp
    scenarios/file/test_tracking_scenario.cpp scenarios/run/test_tracking_run.cpp
    scenarios/tracks/test_recorded_track.cpp scenarios/tracks/test_detections.cpp
    scenarios/tracks/test_flight_logs.cpp scenarios/run/test_runner.cpp
    scenarios/run/test_horizons.cpp scenarios/run/test_tuning.cpp scenarios/sweeps/test_sweep.cpp
    scenarios/experiments/test_identification_experiment.cpp
    scenarios/experiments/test_comparison_experiment.cpp
    scenarios/experiments/test_ngrc_experiment.cpp scenarios/expectations/test_expectations.cpp
    report/test_report.cpp
    render/test_render.cpp render/test_video_encoder.cpp external/test_external.cpp external/test_external_protocol.cpp plugins/test_plugins.cpp
    main.cpp test_paths.cpp)
  target_include_directories(chaostrack_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # The tests' own code at -O1 (the libraries they test keep their build's
  # flags): their Eigen- and gtest-heavy files compile a quarter faster.
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(chaostrack_tests PRIVATE -O1)
  endif()
  target_link_libraries(chaostrack_tests PRIVATE chaostrack::render chaostrack::report chaostrack::scenarios chaostrack::sim
                                                 chaostrack::filters chaostrack::otp_ssct
                                                 chaostrack::learners chaostrack::reservoir chaostrack::analogues chaostrack::ensemble chaostrack::calibration chaostrack::tracking chaostrack::factory chaostrack::external GTest::gtest fmt::fmt
                                                 Boost::headers opencv_videoio FFmpeg::FFmpeg)
  # No absolute path is compiled in (test_paths.hpp finds the files at run
  # time), so that a compiler cache serves a clone at another path.
  target_compile_definitions(chaostrack_tests PRIVATE CHAOSTRACK_PYTHON="${CHAOSTRACK_PYTHON}")
  chaostrack_configure_target(chaostrack_tests)
  # The whole program runs once, in one process and shuffled (a test that
  # depends on another's leftovers fails), then ctest's entry for each test
  # reads its result back (main.cpp, gtest_result.sh): one process instead
  # of one per test, each test still its own ctest entry. A test run alone
  # (ctest -R NAME -FA gtest) runs in its own process.
  set(gtest_results ${CMAKE_CURRENT_BINARY_DIR}/gtest-results)
  set(test_environment CHAOSTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                       CHAOSTRACK_TEST_BINARY_DIR=${CMAKE_CURRENT_BINARY_DIR})
  # It passes whatever its tests do (each test's own entry reports it), so that
  # a failing test fails by its name, not as every test "Not Run".
  add_test(NAME gtest.one-process
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gtest_result.sh --one-process ${gtest_results}
                   $<TARGET_FILE:chaostrack_tests> --gtest_shuffle --gtest_random_seed=1)
  add_test(NAME gtest.results-removed COMMAND ${CMAKE_COMMAND} -E rm -rf ${gtest_results})
  set_tests_properties(gtest.one-process PROPERTIES FIXTURES_SETUP gtest ENVIRONMENT
                                                    "${test_environment}")
  set_tests_properties(gtest.results-removed PROPERTIES FIXTURES_CLEANUP gtest)
  set_target_properties(chaostrack_tests PROPERTIES CROSSCOMPILING_EMULATOR
                        "bash;${CMAKE_CURRENT_SOURCE_DIR}/gtest_result.sh;${gtest_results}")
  gtest_discover_tests(chaostrack_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
                       PROPERTIES FIXTURES_REQUIRED gtest)

  # Plugins load into the test program as into chaostrack: its symbols exported.
  # The example plugin and one per way a plugin can be wrong (tests/plugins/).
  set_target_properties(chaostrack_tests PROPERTIES ENABLE_EXPORTS ON)
  chaostrack_add_plugin(line_fit ${PROJECT_SOURCE_DIR}/examples/plugin/line_fit.cpp)
  set(test_plugins line_fit)
  foreach(name abi_mismatch not_a_plugin undefined_symbol taken_name)
    chaostrack_add_plugin(${name} plugins/${name}.cpp)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY
                                             ${CMAKE_CURRENT_BINARY_DIR}/test-plugins)
    list(APPEND test_plugins ${name})
  endforeach()
  foreach(name ${test_plugins})
    chaostrack_configure_target(${name}) # the same sanitizers as the program loading it
  endforeach()
  add_dependencies(chaostrack_tests ${test_plugins})
  add_test(NAME cli.plugin COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_plugin_test.sh
                                   $<TARGET_FILE:chaostrack> $<TARGET_FILE:line_fit>
                                   ${PROJECT_SOURCE_DIR}/examples/plugin/line-fit.yaml)

  add_test(NAME cli.simulate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
                                     $<TARGET_FILE:chaostrack>)
  add_test(NAME cli.run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_run_test.sh
                                $<TARGET_FILE:chaostrack> ${PROJECT_SOURCE_DIR}/scenarios/shipped)

  # Independent references in NumPy (Debian's python3-numpy, so Debian's own
  # interpreter, whatever python3 is first on PATH).
  add_test(NAME reference.filters
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reference/run_reference.sh
                   $<TARGET_FILE:chaostrack> ${PROJECT_SOURCE_DIR}/scenarios/shipped
                   ${CHAOSTRACK_PYTHON})

  # CI-grade results: expectations, exit 3, JUnit, summaries, compare, reports.
  add_test(NAME cli.ci COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_ci_test.sh
                               $<TARGET_FILE:chaostrack> ${CHAOSTRACK_PYTHON})
  # The shipped suite meets its own expectations (exit 0), full length.
  add_test(NAME suite.expectations
           COMMAND bash -c "out=$(mktemp -d) && $<TARGET_FILE:chaostrack> run --no-video --no-plots --no-report --out $out >$out.log 2>&1; code=$?; tail -n 40 $out.log; rm -rf $out $out.log; exit $code")
  set_tests_properties(suite.expectations PROPERTIES TIMEOUT 900)
  # The reports in a real browser (Debian's chromium, chromium-driver, python3-selenium).
  add_test(NAME report.browser
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/browser_test.sh
                   $<TARGET_FILE:chaostrack> ${CHAOSTRACK_PYTHON}
                   ${CMAKE_CURRENT_SOURCE_DIR}/report/check_in_browser.py
                   ${PROJECT_SOURCE_DIR}/scenarios/shipped)
  set_tests_properties(report.browser PROPERTIES TIMEOUT 300)
  # examples/ci: the workflow parses and every command in it exists.
  add_test(NAME examples.ci COMMAND ${CHAOSTRACK_PYTHON}
                                    ${CMAKE_CURRENT_SOURCE_DIR}/report/check_workflow.py
                                    ${PROJECT_SOURCE_DIR} $<TARGET_FILE:chaostrack>)

  add_test(NAME cli.sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep_test.sh
                                  $<TARGET_FILE:chaostrack>)

  # The README's "Testing your own predictor" blocks as written: an external
  # predictor in Python and in C++, a plugin and the consumer program built
  # against an installed tree (find_package(chaostrack)), run through it.
  add_test(NAME readme.snippets COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_snippets_test.sh
                                        ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(readme.snippets PROPERTIES TIMEOUT 900)
  # The scenarios library's rooms: no include or link climbs back up.
  add_test(NAME scenarios.rooms COMMAND ${CHAOSTRACK_PYTHON}
                                        ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/rooms_check.py
                                        ${PROJECT_SOURCE_DIR})
  # Every hand fault of tests/mutation/faults.tsv still applies (its text is
  # in the source once): the mutation check itself is not in CI.
  add_test(NAME mutation.faults_apply
           COMMAND ${CHAOSTRACK_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mutation/run --check)
  # Each Quick start command sets every CMake option it relies on.
  add_test(NAME quickstart.options COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/quickstart_options_test.sh
                                           ${PROJECT_SOURCE_DIR}/quickstart)
  # Snapshots of every seeded output (tests/snapshots/README.md): bit for bit
  # on the toolchain that wrote them, so the release build checks them.
  add_executable(snapshot_image_tiles snapshots/image_tiles.cpp)
  target_link_libraries(snapshot_image_tiles PRIVATE opencv_imgcodecs)
  chaostrack_configure_target(snapshot_image_tiles)
  add_test(NAME snapshots
           COMMAND ${CHAOSTRACK_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/snapshots/snapshot.py check
                   --bin $<TARGET_FILE:chaostrack> --tiles $<TARGET_FILE:snapshot_image_tiles>
                   --toolchain "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE}")
  set_tests_properties(snapshots PROPERTIES TIMEOUT 600)
  # The slow end-to-end suites (the whole shipped suite, the README's blocks
  # with their builds, the browser, the snapshots): the release build runs them, the
  # sanitizer build does not (./quickstart test: ctest -LE end-to-end), as
  # they take no code path the GoogleTest program and the cli.* scripts miss.
  set_tests_properties(suite.expectations readme.snippets report.browser snapshots
                       PROPERTIES LABELS end-to-end)
endif()

if(CHAOSTRACK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  add_executable(chaostrack_bench_sim bench_sim.cpp)
  target_link_libraries(chaostrack_bench_sim PRIVATE chaostrack::sim benchmark::benchmark)
  chaostrack_configure_target(chaostrack_bench_sim)
  add_executable(chaostrack_bench_identification bench_identification.cpp)
  target_link_libraries(chaostrack_bench_identification PRIVATE chaostrack::identification
                                                                benchmark::benchmark)
  chaostrack_configure_target(chaostrack_bench_identification)
  add_executable(chaostrack_bench_predictors bench_predictors.cpp)
  target_link_libraries(chaostrack_bench_predictors PRIVATE chaostrack::factory chaostrack::filters chaostrack::calibration chaostrack::analogues
                                                            chaostrack::otp_ssct chaostrack::sim
                                                            benchmark::benchmark fmt::fmt)
  chaostrack_configure_target(chaostrack_bench_predictors)
  # The protocol's cost per step, with the C++ example as the child.
  add_executable(chaostrack_external_cv ${PROJECT_SOURCE_DIR}/examples/external/cv_extrapolator.cpp)
  target_link_libraries(chaostrack_external_cv PRIVATE nlohmann_json::nlohmann_json)
  add_executable(chaostrack_bench_external bench_external.cpp test_paths.cpp)
  target_link_libraries(chaostrack_bench_external PRIVATE chaostrack::external benchmark::benchmark)
  target_compile_definitions(chaostrack_bench_external PRIVATE CHAOSTRACK_PYTHON="${CHAOSTRACK_PYTHON}")
  add_dependencies(chaostrack_bench_external chaostrack_external_cv)
  chaostrack_configure_target(chaostrack_bench_external)
  add_executable(chaostrack_bench_radar_filters bench_radar_filters.cpp)
  target_link_libraries(chaostrack_bench_radar_filters PRIVATE chaostrack::filters benchmark::benchmark)
  chaostrack_configure_target(chaostrack_bench_radar_filters)
  add_executable(chaostrack_bench_tracking bench_tracking.cpp test_paths.cpp)
  target_link_libraries(chaostrack_bench_tracking PRIVATE chaostrack::tracking chaostrack::scenarios
                                                          benchmark::benchmark)
  chaostrack_configure_target(chaostrack_bench_tracking)
  add_executable(chaostrack_bench_sweep bench_sweep.cpp test_paths.cpp)
  target_link_libraries(chaostrack_bench_sweep PRIVATE chaostrack::scenarios benchmark::benchmark)
  chaostrack_configure_target(chaostrack_bench_sweep)
  add_executable(chaostrack_bench_render bench_render.cpp test_paths.cpp)
  target_link_libraries(chaostrack_bench_render PRIVATE chaostrack::render benchmark::benchmark)
  chaostrack_configure_target(chaostrack_bench_render)
endif()

# libFuzzer on the scenario loader, the CSV track reader and sweep files
# (clang only): -DCHAOSTRACK_FUZZ=ON, which instruments every library for it
# too; with the tests ON the same tree builds the tests under the sanitizers.
# The fuzz targets are built by `cmake --build DIR --target chaostrack_fuzzers`
# (not by default: ./quickstart test times them as a stage of their own).
if(CHAOSTRACK_FUZZ)
  set(CHAOSTRACK_FUZZ_SECONDS 40 CACHE STRING "How long each fuzz test runs, s")
  add_custom_target(chaostrack_fuzzers)
  foreach(target scenario_loader track_reader sweep_loader)
    add_executable(chaostrack_fuzz_${target} EXCLUDE_FROM_ALL fuzz_${target}.cpp test_paths.cpp)
    add_dependencies(chaostrack_fuzzers chaostrack_fuzz_${target})
    target_link_libraries(chaostrack_fuzz_${target} PRIVATE chaostrack::scenarios)
    target_link_options(chaostrack_fuzz_${target} PRIVATE -fsanitize=fuzzer)
    chaostrack_configure_target(chaostrack_fuzz_${target})
  endforeach()
  set(seeds_scenario_loader ${PROJECT_SOURCE_DIR}/scenarios/shipped)
  set(seeds_track_reader ${CMAKE_CURRENT_SOURCE_DIR}/fuzz-seeds/track)
  set(seeds_sweep_loader ${CMAKE_CURRENT_SOURCE_DIR}/fuzz-seeds/sweep)
  set(pattern_track_reader "*.csv")
  foreach(target scenario_loader track_reader sweep_loader)
    add_test(NAME fuzz.${target}
             COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:chaostrack_fuzz_${target}>
                     -DSEEDS=${seeds_${target}} "-DPATTERN=${pattern_${target}}"
                     -DCORPUS=${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus-${target}
                     -DSECONDS=${CHAOSTRACK_FUZZ_SECONDS} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
    set_tests_properties(fuzz.${target} PROPERTIES TIMEOUT 600 LABELS fuzz)
  endforeach()
endif()
