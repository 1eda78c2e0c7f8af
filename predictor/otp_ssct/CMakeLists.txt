# The OTP-SSCT room: embedding selection, the dynamic split window,
# spatiotemporal weights, residual compensation, the predictor (Algorithm 1).
chaostrack_add_library(
  otp_ssct
  SOURCES src/embedding.cpp src/dynamic_split_window.cpp src/spatiotemporal.cpp
          src/residual_compensator.cpp src/window_support.cpp src/window_history.cpp src/otp_ssct.cpp
          src/robust_otp_ssct.cpp
  PUBLIC_DEPS chaostrack::identification chaostrack::predictor
  PRIVATE_DEPS fmt::fmt)
