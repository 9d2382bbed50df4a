# The Python module `snapplan` (docs/python.md): snapplan/__init__.py over the compiled
# snapplan._snapplan (pybind11), laid out in the build folder as it is installed, so the
# tests import it from there (PYTHONPATH=<build>/python).
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 REQUIRED CONFIG)
pybind11_add_module(snapplan_python MODULE src/module.cpp)
target_link_libraries(snapplan_python PRIVATE snapplan_planner)
snapplan_set_warnings(snapplan_python)
set_target_properties(snapplan_python PROPERTIES OUTPUT_NAME _snapplan
                                                 LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/snapplan)
configure_file(snapplan/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/snapplan/__init__.py COPYONLY)

set(SNAPPLAN_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `snapplan` is installed, relative to the prefix (Debian's layout)")
install(TARGETS snapplan_python LIBRARY DESTINATION ${SNAPPLAN_PYTHON_INSTALL_DIR}/snapplan)
install(FILES snapplan/__init__.py DESTINATION ${SNAPPLAN_PYTHON_INSTALL_DIR}/snapplan)
