# The learners room: experiment 3's KLMS, KRLS (dlib), SVR (libsvm) and LSTM
# on OTP-SSCT's window; the only room that needs dlib and libsvm.
chaostrack_add_library(
  learners
  SOURCES src/windowed_regression.cpp src/kernel_learners.cpp src/lstm.cpp
          src/register_learners.cpp
  PUBLIC_DEPS chaostrack::otp_ssct chaostrack::predictor
  PRIVATE_DEPS fmt::fmt dlib::dlib LIBSVM::LIBSVM)
