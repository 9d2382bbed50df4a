#pragma once
// Plan files, format "snapplan.plan/1" (schema: schema/snapplan.plan-1.schema.json, prose:
// docs/file-formats.md). Coefficients are the Legendre-basis coefficients of
// legendre_basis.h, written with 17 significant digits so that they read back bit-exact.
// Optionally each segment also carries its power-basis coefficients in local time.
#include "snapplan/planner/io/file_formats.h"
#include "snapplan/planner/model/plan.h"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace snapplan::planner {

struct PlanFileOptions {
  bool monomial = false;  // add "monomial": {x, y, z, yaw} per segment
};

std::string write_plan_text(const Plan& plan, const PlanFileOptions& options = {});

struct PlanReadResult {
  std::optional<Plan> plan;
  std::vector<ValidationError> errors;
};
// Reads a plan file back (status, basis, costs and the trajectories), checking every field.
PlanReadResult read_plan_text(std::string_view text);
PlanReadResult read_plan_file(const std::filesystem::path& path);

}  // namespace snapplan::planner
