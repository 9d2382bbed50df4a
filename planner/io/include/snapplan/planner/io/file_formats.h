#pragma once
// The format names our files carry in "format" (docs/file-formats.md): each reader knows
// the other's, to say "this is a plan file, not a problem" rather than list unknown fields.
#include <string_view>

namespace snapplan::planner {

inline constexpr std::string_view kProblemFormat = "snapplan.problem/1";
inline constexpr std::string_view kPlanFormat = "snapplan.plan/1";

}  // namespace snapplan::planner
