# The identification room: the Volterra structure, its fitness, WLS, PSO with
# the paper's initial populations, and experiment 2's IPSO, GA and BAS.
chaostrack_add_library(
  identification
  SOURCES src/volterra.cpp src/identification.cpp src/initial_population.cpp src/particle_swarm.cpp
          src/population_search.cpp src/improved_particle_swarm.cpp src/genetic_algorithm.cpp
          src/beetle_antennae_search.cpp src/ridge.cpp
  PUBLIC_DEPS chaostrack::predictor
  PRIVATE_DEPS fmt::fmt)
