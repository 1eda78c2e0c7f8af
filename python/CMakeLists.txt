# The Python module: chaostrack (package, python/chaostrack/) over _chaostrack
# (pybind11). Built against the interpreter CHAOSTRACK_PYTHON names (Debian's
# own, whose headers and numpy pybind11-dev and python3-numpy serve), never
# whatever python3 is first on PATH.
set(Python3_EXECUTABLE ${CHAOSTRACK_PYTHON})
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)
message(STATUS "chaostrack Python module for ${Python3_EXECUTABLE} (Python ${Python3_VERSION})")

# Without pybind11's link-time optimisation: the module is glue, and LTO made
# its link 13 s of serial time in every build, a warm compiler cache's too.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(_chaostrack src/module.cpp src/yaml_objects.cpp src/python_predictor.cpp)
target_link_libraries(_chaostrack PRIVATE chaostrack::render chaostrack::report chaostrack::scenarios
                                          chaostrack::factory yaml-cpp fmt::fmt
                                          nlohmann_json::nlohmann_json)
chaostrack_configure_target(_chaostrack)
# Usable from the build tree: PYTHONPATH=build/release/python
set_target_properties(_chaostrack PROPERTIES LIBRARY_OUTPUT_DIRECTORY
                                             ${CMAKE_CURRENT_BINARY_DIR}/chaostrack)
configure_file(chaostrack/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/chaostrack/__init__.py COPYONLY)

set(CHAOSTRACK_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages
    CACHE PATH "Where cmake --install puts the chaostrack package (relative: under the prefix)")
install(TARGETS _chaostrack LIBRARY DESTINATION ${CHAOSTRACK_PYTHON_INSTALL_DIR}/chaostrack)
install(FILES chaostrack/__init__.py DESTINATION ${CHAOSTRACK_PYTHON_INSTALL_DIR}/chaostrack)
