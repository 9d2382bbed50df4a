# What people look at: a plan's dynamics as table columns (snapplan sample --dynamics) and its
# pictures (snapplan plot). Above analysis (the flatness map) and io (the CSV writer).
snapplan_add_library(snapplan_views
  SOURCES
    src/dynamics.cpp
    src/plot.cpp
  PUBLIC_DEPENDS snapplan_analysis snapplan_io)
