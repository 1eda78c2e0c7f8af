# The predictor library in rooms (README.md): the interface, the parameter
# declarations and the registry here; each room a target of its own.
chaostrack_add_library(
  predictor
  SOURCES src/predictor.cpp src/parameters.cpp src/registry.cpp src/seeds.cpp
          src/online_aggregation.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)

add_subdirectory(filters)        # chaostrack::filters
add_subdirectory(identification) # chaostrack::identification
add_subdirectory(otp_ssct)       # chaostrack::otp_ssct
add_subdirectory(learners)       # chaostrack::learners (dlib, libsvm)
add_subdirectory(reservoir)      # chaostrack::reservoir (NG-RC)
add_subdirectory(analogues)      # chaostrack::analogues (nanoflann)
add_subdirectory(ensemble)       # chaostrack::ensemble (the mixture)
add_subdirectory(external)       # chaostrack::external (a child process)
add_subdirectory(calibration)    # chaostrack::calibration (adaptive conformal regions)
add_subdirectory(tracking)       # chaostrack::tracking (gating and association)

# Every built-in type in one registry: chaostrack::factory.
# Every built-in type in one registry, and run-time plugins (dlopen) adding to it.
chaostrack_add_library(
  factory
  SOURCES src/factory.cpp src/plugins.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS chaostrack::filters chaostrack::otp_ssct chaostrack::learners chaostrack::reservoir
               chaostrack::analogues
               chaostrack::ensemble chaostrack::external
               fmt::fmt ${CMAKE_DL_LIBS}
  NO_HEADERS)

# What a run-time plugin compiles against: the headers, no library. The
# program that loads it (chaostrack, built with ENABLE_EXPORTS) has the code.
add_library(chaostrack_plugin INTERFACE)
add_library(chaostrack::plugin ALIAS chaostrack_plugin)
set_target_properties(chaostrack_plugin PROPERTIES EXPORT_NAME plugin)
target_include_directories(
  chaostrack_plugin INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(chaostrack_plugin INTERFACE Eigen3::Eigen)
target_compile_features(chaostrack_plugin INTERFACE cxx_std_17)
if(CHAOSTRACK_SANITIZE) # as the program (Eigen allocates differently under ASan)
  target_compile_options(chaostrack_plugin INTERFACE -fsanitize=address,undefined
                                                     -fno-sanitize-recover=all)
  target_link_options(chaostrack_plugin INTERFACE -fsanitize=address,undefined)
endif()
install(TARGETS chaostrack_plugin EXPORT chaostrackTargets)
