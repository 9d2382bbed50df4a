# The min-snap QPs: per-axis problems, nondimensionalisation, inequality rows, the joint
# x/y/z QP, the backend choice.
snapplan_add_library(snapplan_formulation
  SOURCES
    src/min_snap_problem.cpp
    src/min_snap_chain.cpp
    src/direct_min_snap.cpp
    src/nondimensional.cpp
    src/constraint_family.cpp
    src/inequality_constraints.cpp
    src/motion_limits.cpp
    src/joint_position_qp.cpp
  PUBLIC_DEPENDS snapplan_model snapplan_solvers)
