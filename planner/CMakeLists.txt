snapplan_add_library(snapplan_planner
  SOURCES
    src/legendre_basis.cpp
    src/piecewise_polynomial.cpp
    src/problem.cpp
    src/vehicle_model.cpp
    src/flatness.cpp
    src/bernstein.cpp
    src/feasibility.cpp
    src/flight_simulator.cpp
    src/min_snap_problem.cpp
    src/keyframe_planner.cpp
    src/joint_position_qp.cpp
    src/obstacle_avoidance.cpp
    src/nondimensional.cpp
    src/segment_times.cpp
    src/plan.cpp
    src/json_fields.cpp
    src/problem_file.cpp
    src/plan_file.cpp
    src/sampling.cpp
    src/scaling.cpp
    src/inequality_constraints.cpp
  PUBLIC_DEPENDS snapplan_solvers snapplan_geometry Eigen3::Eigen
  PRIVATE_DEPENDS nlohmann_json::nlohmann_json)
