# The metrics room: accuracy, consistency (Boost.Math's chi-square quantiles)
# and timing of any predictor's output; GOSPA and OSPA between sets (dlib's
# Hungarian assignment).
chaostrack_add_library(
  metrics
  SOURCES src/metrics.cpp src/consistency.cpp src/diebold_mariano.cpp src/seed_tests.cpp
          src/gospa.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt Boost::headers dlib::dlib)
