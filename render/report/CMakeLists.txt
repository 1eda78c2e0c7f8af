# The report room: results folders (metrics.json) read back and written as a
# CI reads them: JUnit XML, a Markdown job summary, regression comparisons and
# self-contained HTML pages. Works on the files, so a result from another
# machine or an older build compares like one of now.
chaostrack_add_library(
  report
  SOURCES src/results_folder.cpp src/junit.cpp src/summary_markdown.cpp src/compare.cpp
          src/html_report.cpp src/sweep_compare.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS chaostrack::sim chaostrack::metrics fmt::fmt)
