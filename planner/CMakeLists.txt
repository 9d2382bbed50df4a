# planner/ in one-way layers, each its own library (docs/architecture.md):
#   polynomial → model → formulation → analysis, io → snapplan_planner (this folder).
# A part links only the parts below it; scripts/check-includes.py checks the #include lines.
add_subdirectory(polynomial)
add_subdirectory(model)
add_subdirectory(formulation)
add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(views)

# The planner itself: keyframe planning, segment times and the obstacle search, which
# orchestrate the parts. Linking it gives every part.
snapplan_add_library(snapplan_planner
  SOURCES
    src/keyframe_planner.cpp
    src/collision_avoidance.cpp
    src/segment_times.cpp
    src/intercept.cpp
  PUBLIC_DEPENDS snapplan_formulation snapplan_analysis snapplan_io snapplan_views snapplan_solvers)
