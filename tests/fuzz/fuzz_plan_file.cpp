// libFuzzer target: any bytes as a plan file (planner/io/plan_file.h). Beyond not crashing
// or hanging: one outcome with reasons, and a plan read writes a file that reads back and
// writes the same text (17 significant digits read back bit-exact).
#include "round_trips.h"
#include "snapplan/planner/io/plan_file.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace snapplan;
  const planner::PlanReadResult read =
      planner::read_plan_text(std::string_view(reinterpret_cast<const char*>(data), size));
  fuzz::require_one_outcome(read.plan.has_value(), read.errors);
  if (!read.plan) return 0;
  const std::string written = planner::write_plan_text(*read.plan);
  const planner::PlanReadResult again = planner::read_plan_text(written);
  fuzz::require(again.plan.has_value(), "a plan read writes a file that reads back");
  fuzz::require(planner::write_plan_text(*again.plan) == written, "plan -> file -> plan is the identity");
  return 0;
}
