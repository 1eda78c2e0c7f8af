# The reservoir room: next-generation reservoir computing (NG-RC).
chaostrack_add_library(
  reservoir
  SOURCES src/ngrc.cpp
  PUBLIC_DEPS chaostrack::identification chaostrack::predictor
  PRIVATE_DEPS chaostrack::otp_ssct fmt::fmt)
