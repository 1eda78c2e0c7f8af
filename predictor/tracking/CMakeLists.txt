# The tracking room: associating detections with tracks (gating, global
# nearest neighbour by dlib's Hungarian assignment, the PDA update), for a
# tracker composed of any predictors.
chaostrack_add_library(
  tracking
  SOURCES src/association.cpp src/pda.cpp src/jpda.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt Boost::headers dlib::dlib nanoflann::nanoflann)
