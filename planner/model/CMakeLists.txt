# Problem and plan types, vehicle models, validation.
snapplan_add_library(snapplan_model
  SOURCES
    src/problem.cpp
    src/problem_builder.cpp
    src/validation.cpp
    src/vehicle_model.cpp
    src/plan.cpp
    src/team.cpp
    src/yaw.cpp
    src/time_allocation.cpp
    src/attitude.cpp
    src/target.cpp
  PUBLIC_DEPENDS snapplan_polynomial snapplan_geometry snapplan_solvers)
