#pragma once
// Small problems and plans that several tests share, each built from a problem file text so
// that the file reader's defaults apply as for a user.
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <gtest/gtest.h>

#include <string>

namespace snapplan::planner::test_problems {

// The README's problem: one Hummingbird, three keyframes, an interior velocity component.
inline const char* const kGood = R"({"format": "snapplan.problem/1",
 "basis": {"coefficients": 10, "minimize_derivative": 4},
 "vehicles": [{"id": "quad", "model": "hummingbird",
   "keyframes": [{"t": 0.0, "position": [0,0,1], "yaw": 0.0},
                 {"t": 1.5, "position": [1,2,1], "velocity": [null, 0.0, null]},
                 {"t": 3.0, "position": [2,0,1], "yaw": 1.0}]}]})";

// A problem file with the given "vehicles" array (and `extra` members before it, each
// ending in a comma).
inline std::string with_vehicles(const std::string& vehicles, const std::string& extra = "") {
  return R"({"format": "snapplan.problem/1", )" + extra + R"("vehicles": )" + vehicles + "}";
}

// The README's three keyframes for "quad" (0–3 s) and a one-segment move of a kquad65
// "second" (1–2 s): two vehicles of different models, times and segment counts.
inline Plan two_vehicle_plan() {
  const auto read = read_problem_text(R"({"format": "snapplan.problem/1",
    "vehicles": [{"id": "quad", "keyframes": [{"t": 0.0, "position": [0,0,1], "yaw": 0.0},
                 {"t": 1.5, "position": [1,2,1], "velocity": [null, 0.0, null]},
                 {"t": 3.0, "position": [2,0,1], "yaw": 1.0}]},
                 {"id": "second", "model": "kquad65", "keyframes": [{"t": 1.0, "position": [0,0,0]},
                 {"t": 2.0, "position": [0,1,0]}]}]})");
  EXPECT_TRUE(read.problem);
  return plan_keyframes(*read.problem);
}

}  // namespace snapplan::planner::test_problems
