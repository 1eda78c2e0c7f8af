chaostrack_add_library(
  sim
  SOURCES src/cvode_integrator.cpp src/erk_integrator.cpp src/sundials_callbacks.cpp src/models.cpp src/maneuver.cpp src/simulator.cpp
          src/sensor.cpp src/radar.cpp src/csv_output.cpp src/schedule_spec.cpp src/paper_cases.cpp
          src/kinematic.cpp src/units.cpp src/waypoints.cpp src/clutter.cpp
  PUBLIC_DEPS Eigen3::Eigen SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial
  PRIVATE_DEPS SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense SUNDIALS::sunnonlinsolfixedpoint
               fmt::fmt)
