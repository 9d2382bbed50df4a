#pragma once
// Reading problem files, format "snapplan.problem/1" (schema: schema/snapplan.problem-1.schema.json,
// prose: docs/file-formats.md). The reader checks syntax and types, applies the file's
// defaults, then runs validate(): a problem comes back only when it can be planned.
//
// Defaults: at the first and last keyframe an absent derivative of order 1..k−1 is 0
// (rest) and an absent yaw is 0; elsewhere an absent value is free. An explicit null is
// always free.
#include "snapplan/planner/io/file_formats.h"
#include "snapplan/planner/model/problem.h"

#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

namespace snapplan::planner {

struct ProblemReadResult {
  std::optional<Problem> problem;       // set when errors is empty
  std::vector<ValidationError> errors;  // every error found, each with its JSON path
};

ProblemReadResult read_problem_text(std::string_view text);
ProblemReadResult read_problem_file(const std::filesystem::path& path);

}  // namespace snapplan::planner
