# The tracking room: associating detections with tracks (gating in a k-d
# tree, global nearest neighbour by dlib's Hungarian assignment, PDA, JPDA)
# and a multi-target tracker whose tracks are any predictors.
chaostrack_add_library(
  tracking
  SOURCES src/association.cpp src/pda.cpp src/jpda.cpp src/tracker.cpp
  PUBLIC_DEPS chaostrack::predictor Eigen3::Eigen
  PRIVATE_DEPS chaostrack::calibration fmt::fmt Boost::headers dlib::dlib nanoflann::nanoflann)
