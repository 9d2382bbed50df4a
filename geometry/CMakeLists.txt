# Header-only for now: shapes that the obstacle and corridor work builds on.
add_library(snapplan_geometry INTERFACE)
target_include_directories(snapplan_geometry INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snapplan_geometry INTERFACE Eigen3::Eigen)
