# What a plan means for its vehicle: flatness maps, feasibility, flight simulation, FCL
# clearance, plan scaling that re-runs the checks.
snapplan_add_library(snapplan_analysis
  SOURCES
    src/flatness.cpp
    src/feasibility.cpp
    src/flight_simulator.cpp
    src/clearance_check.cpp
    src/plan_scaling.cpp
    src/separation_check.cpp
  PUBLIC_DEPENDS snapplan_model
  PRIVATE_DEPENDS Threads::Threads)
