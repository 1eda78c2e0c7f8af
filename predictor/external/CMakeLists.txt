# The external room: predictors in another process (POSIX: fork, exec, a socket).
chaostrack_add_library(
  external
  SOURCES src/child_process.cpp src/external.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
