# Runs a fuzzer for SECONDS on a corpus seeded with the files SEEDS/PATTERN
# (default *.yaml), copied so the source tree is never written.
if(NOT EXISTS ${FUZZER})
  message(FATAL_ERROR "${FUZZER} is not built: cmake --build <dir> --target chaostrack_fuzzers")
endif()
if(NOT PATTERN)
  set(PATTERN "*.yaml")
endif()
file(MAKE_DIRECTORY ${CORPUS})
file(GLOB seeds ${SEEDS}/${PATTERN})
file(COPY ${seeds} DESTINATION ${CORPUS})
execute_process(COMMAND ${FUZZER} -max_total_time=${SECONDS} -max_len=8192 -timeout=10
                        -rss_limit_mb=4096 -print_final_stats=1 ${CORPUS}
                RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "the fuzzer found a problem (exit ${status}); see the crash-* file above")
endif()
