cmake_minimum_required(VERSION 3.25)
project(chaostrack VERSION 0.1.0 LANGUAGES CXX)

# Libraries of this project, in data-flow order (one folder, one target).
option(CHAOSTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CHAOSTRACK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CHAOSTRACK_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
option(CHAOSTRACK_FUZZ "Build the libFuzzer targets (clang), everything instrumented" OFF)
option(CHAOSTRACK_WITH_MPI "chaostrack sweep across machines with MPI, if OpenMPI is found" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_EXTENSIONS OFF)
# The static libraries also go into the Python module, a shared library.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(chaostrackBuildSpeed) # ccache, mold

include(GNUInstallDirs)
# chaostrack_configure_target(<target>): the project's own compile settings.
# Warnings are errors on our code only; dependencies come in as SYSTEM includes
# through their imported targets, so their warnings do not break the build.
function(chaostrack_configure_target target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  # No absolute path of this checkout in the objects: a compiler cache serves
  # a clone elsewhere (cmake/chaostrackBuildSpeed.cmake).
  target_compile_options(${target} PRIVATE -ffile-prefix-map=${PROJECT_SOURCE_DIR}/=)
  if(CHAOSTRACK_SANITIZE OR CHAOSTRACK_FUZZ)
    # PUBLIC: Eigen allocates differently under ASan, so every translation unit
    # sharing Eigen objects with this one must be built the same way. With
    # CHAOSTRACK_FUZZ also libFuzzer's coverage, so that one tree builds the
    # tests under the sanitizers and the fuzz targets (./quickstart test).
    set(sanitizers address,undefined)
    if(CHAOSTRACK_FUZZ)
      string(APPEND sanitizers ",fuzzer-no-link")
    endif()
    target_compile_options(${target} PUBLIC -fsanitize=${sanitizers} -fno-sanitize-recover=all
                                            -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# chaostrack_add_library(<name> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ... [NO_HEADERS]):
# builds chaostrack::<name> from the current folder's src/ with headers in its include/.
function(chaostrack_add_library name)
  cmake_parse_arguments(ARG "NO_HEADERS" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target chaostrack_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(chaostrack::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME chaostrack_${name})
  target_include_directories(
    ${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  chaostrack_configure_target(${target})
  install(TARGETS ${target} EXPORT chaostrackTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(NOT ARG_NO_HEADERS) # NO_HEADERS: a second target over the same include/
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()

# Every dependency is a Debian package found by its own CMake config (or, for
# libsvm and FFmpeg, which ship none, by a find module in cmake/).
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode arkode nvecserial sunlinsoldense
             sunmatrixdense sunnonlinsolfixedpoint)
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(yaml-cpp 0.7 REQUIRED CONFIG)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
# OpenCV without highgui: nothing may need a display.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Threads REQUIRED)
include(chaostrackPlugin) # chaostrack_add_plugin, for the tests and users alike
find_package(dlib 19.24 REQUIRED CONFIG) # KRLS
find_package(LIBSVM 3.24 REQUIRED)       # epsilon-SVR; cmake/FindLIBSVM.cmake
find_package(TBB 2021 REQUIRED CONFIG)   # runs and sweep cases in parallel
find_package(NLopt 2.7 REQUIRED CONFIG)  # chaostrack tune: derivative-free searches (libnlopt-cxx-dev)
find_package(nanoflann 1.4 REQUIRED CONFIG) # analog's k-d tree (libnanoflann-dev)
find_package(FFmpeg 59 REQUIRED)          # the video's encoder; cmake/FindFFmpeg.cmake
if(CHAOSTRACK_WITH_MPI)
  find_package(MPI COMPONENTS CXX) # optional: sweeps across machines (the C API from C++)
endif()

add_subdirectory(sim)
add_subdirectory(predictor)
add_subdirectory(scenarios)
add_subdirectory(render)
option(CHAOSTRACK_PYTHON_MODULE
       "Build the Python module (pybind11), and `chaostrack --python FILE.py` with it" ON)
set(CHAOSTRACK_PYTHON /usr/bin/python3 CACHE FILEPATH
    "The Python the module is built for and the tests run (Debian's, which python3-numpy serves)")
if(CHAOSTRACK_PYTHON_MODULE AND NOT CHAOSTRACK_FUZZ)
  add_subdirectory(python) # before tools: the CLI embeds the interpreter
endif()
add_subdirectory(tools)

if(CHAOSTRACK_BUILD_TESTS OR CHAOSTRACK_BUILD_BENCHMARKS OR CHAOSTRACK_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()

# Install and export, so that another project can find_package(chaostrack).
include(CMakePackageConfigHelpers)
set(CHAOSTRACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/chaostrack)
install(EXPORT chaostrackTargets NAMESPACE chaostrack:: DESTINATION ${CHAOSTRACK_CMAKE_DIR})
file(
  WRITE ${CMAKE_CURRENT_BINARY_DIR}/chaostrackConfig.cmake.in
  [=[@PACKAGE_INIT@
include(CMakeFindDependencyMacro)
find_dependency(SUNDIALS 6.4 CONFIG COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense sunnonlinsolfixedpoint)
find_dependency(Eigen3 3.4 CONFIG)
find_dependency(fmt CONFIG)
find_dependency(Boost 1.74) # Boost.Math (headers) in chaostrack::metrics
find_dependency(yaml-cpp 0.7 CONFIG)
find_dependency(nlohmann_json 3.11 CONFIG)
find_dependency(OpenCV 4.6 COMPONENTS core imgproc imgcodecs videoio)
find_dependency(Threads)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_LIST_DIR}")
# Only chaostrack::learners and chaostrack::metrics' GOSPA (and the factory, scenarios and render above them)
# need dlib and libsvm: a program using the filters or OTP-SSCT alone does not.
find_package(dlib 19.24 CONFIG QUIET)
find_package(LIBSVM 3.24 QUIET)
find_dependency(TBB 2021 CONFIG)
find_dependency(NLopt 2.7 CONFIG) # chaostrack::run's tuning
find_dependency(nanoflann 1.4 CONFIG) # chaostrack::analogues' k-d tree
find_dependency(FFmpeg 59) # chaostrack::render's encoder
include("${CMAKE_CURRENT_LIST_DIR}/chaostrackTargets.cmake")
include("${CMAKE_CURRENT_LIST_DIR}/chaostrackPlugin.cmake") # chaostrack_add_plugin
check_required_components(chaostrack)
]=])
configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/chaostrackConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/chaostrackConfig.cmake
                              INSTALL_DESTINATION ${CHAOSTRACK_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/chaostrackConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/chaostrackConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/chaostrackConfigVersion.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/FindLIBSVM.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/FindFFmpeg.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/chaostrackPlugin.cmake
        DESTINATION ${CHAOSTRACK_CMAKE_DIR})
