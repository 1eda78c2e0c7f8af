# The Python bindings, twice from one definition (define_module, in
# src/module.cpp): the extension module chaostrack._chaostrack (pybind11), which
# the package python/chaostrack/ wraps, and the interpreter the chaostrack
# command embeds for --python FILE.py. Built against the interpreter
# CHAOSTRACK_PYTHON names (Debian's own, whose headers and numpy pybind11-dev
# and python3-numpy serve), never whatever python3 is first on PATH.
set(Python3_EXECUTABLE ${CHAOSTRACK_PYTHON})
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module Development.Embed)
find_package(pybind11 2.10 REQUIRED CONFIG)
message(STATUS "chaostrack Python module for ${Python3_EXECUTABLE} (Python ${Python3_VERSION})")

# Without pybind11's link-time optimisation: the module is glue, and LTO made
# its link 13 s of serial time in every build, a warm compiler cache's too.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
# pybind11's own types are hidden; so are ours that hold them.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

add_library(chaostrack_python_bindings STATIC src/module.cpp src/yaml_objects.cpp
                                              src/python_predictor.cpp src/tracking_bindings.cpp)
target_link_libraries(chaostrack_python_bindings
                      PUBLIC pybind11::headers Python3::Module
                      PRIVATE chaostrack::render chaostrack::report chaostrack::scenarios
                              chaostrack::factory yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)
chaostrack_configure_target(chaostrack_python_bindings)

pybind11_add_module(_chaostrack src/extension_module.cpp)
target_link_libraries(_chaostrack PRIVATE chaostrack_python_bindings)
chaostrack_configure_target(_chaostrack)
# Usable from the build tree: PYTHONPATH=build/release/python
set_target_properties(_chaostrack PROPERTIES LIBRARY_OUTPUT_DIRECTORY
                                             ${CMAKE_CURRENT_BINARY_DIR}/chaostrack)
configure_file(chaostrack/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/chaostrack/__init__.py COPYONLY)

# The embedded interpreter, with the package's source compiled in.
file(READ chaostrack/__init__.py CHAOSTRACK_PACKAGE_SOURCE)
configure_file(src/package_source.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/package_source.hpp
               @ONLY)
add_library(chaostrack_python_embedded STATIC src/embedded_python.cpp)
add_library(chaostrack::python_embedded ALIAS chaostrack_python_embedded)
target_include_directories(chaostrack_python_embedded
                           PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(chaostrack_python_embedded PRIVATE chaostrack_python_bindings chaostrack::factory
                                                         pybind11::embed fmt::fmt)
chaostrack_configure_target(chaostrack_python_embedded)

set(CHAOSTRACK_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages
    CACHE PATH "Where cmake --install puts the chaostrack package (relative: under the prefix)")
install(TARGETS _chaostrack LIBRARY DESTINATION ${CHAOSTRACK_PYTHON_INSTALL_DIR}/chaostrack)
install(FILES chaostrack/__init__.py DESTINATION ${CHAOSTRACK_PYTHON_INSTALL_DIR}/chaostrack)
