# A predictor plugin built against an installed chaostrack:
#   cmake -S examples/plugin -B build/plugin -DCMAKE_PREFIX_PATH=<chaostrack's prefix>
#   cmake --build build/plugin
cmake_minimum_required(VERSION 3.25)
project(line_fit_plugin LANGUAGES CXX)
find_package(chaostrack 0.1 REQUIRED CONFIG)
chaostrack_add_plugin(line_fit line_fit.cpp) # line_fit.so
