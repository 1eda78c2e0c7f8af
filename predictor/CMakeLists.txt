# The predictor library in rooms (README.md): the interface, the parameter
# declarations and the registry here; each room a target of its own.
chaostrack_add_library(
  predictor
  SOURCES src/predictor.cpp src/parameters.cpp src/registry.cpp src/seeds.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)

add_subdirectory(filters)        # chaostrack::filters
add_subdirectory(identification) # chaostrack::identification
add_subdirectory(otp_ssct)       # chaostrack::otp_ssct
add_subdirectory(learners)       # chaostrack::learners (dlib, libsvm)
add_subdirectory(external)       # chaostrack::external (a child process)

# Every built-in type in one registry: chaostrack::factory.
chaostrack_add_library(
  factory
  SOURCES src/factory.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS chaostrack::filters chaostrack::otp_ssct chaostrack::learners chaostrack::external
               fmt::fmt
  NO_HEADERS)
