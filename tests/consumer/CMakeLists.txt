# A downstream project using an installed chaostrack.
cmake_minimum_required(VERSION 3.25)
project(chaostrack_consumer LANGUAGES CXX)
find_package(chaostrack 0.1 REQUIRED CONFIG)
add_executable(consumer main.cpp)
# Everything a user's program needs to register a predictor, run and render.
target_link_libraries(consumer PRIVATE chaostrack::factory chaostrack::scenarios chaostrack::render)
# The filters room must not pull in the learners' dlib and libsvm.
foreach(room chaostrack::predictor chaostrack::filters chaostrack::identification chaostrack::otp_ssct)
  get_target_property(deps ${room} INTERFACE_LINK_LIBRARIES)
  if("${deps}" MATCHES "dlib|LIBSVM|svm")
    message(FATAL_ERROR "${room} links ${deps}: only chaostrack::learners may need dlib and libsvm")
  endif()
endforeach()
