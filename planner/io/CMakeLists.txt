# Problem and plan files, sampling to CSV, command output: the only part that knows JSON.
snapplan_add_library(snapplan_io
  SOURCES
    src/json_fields.cpp
    src/problem_file.cpp
    src/plan_file.cpp
    src/sampling.cpp
    src/output_file.cpp
    src/export_formats.cpp
  PUBLIC_DEPENDS snapplan_model
  PRIVATE_DEPENDS nlohmann_json::nlohmann_json)
