// ProblemBuilder gives the problem the file reader gives for the same keyframes (the end
// defaults are one function, apply_end_defaults), and names errors as the reader does.
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/model/problem_builder.h"

#include <gtest/gtest.h>

namespace snapplan::planner {
namespace {

void expect_same_vehicles(const Problem& a, const Problem& b) {
  ASSERT_EQ(a.vehicles.size(), b.vehicles.size());
  for (size_t v = 0; v < a.vehicles.size(); ++v) {
    const Vehicle &x = a.vehicles[v], &y = b.vehicles[v];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.model, y.model);
    ASSERT_EQ(x.keyframes.size(), y.keyframes.size());
    for (size_t k = 0; k < x.keyframes.size(); ++k) {
      EXPECT_EQ(x.keyframes[k].time, y.keyframes[k].time);
      EXPECT_EQ(x.keyframes[k].time_fixed, y.keyframes[k].time_fixed);
      EXPECT_EQ(x.keyframes[k].fixed, y.keyframes[k].fixed) << "keyframe " << k;
    }
    ASSERT_EQ(x.corridors.size(), y.corridors.size());
    for (size_t c = 0; c < x.corridors.size(); ++c) {
      EXPECT_EQ(x.corridors[c].segment, y.corridors[c].segment);
      EXPECT_EQ(x.corridors[c].half_width, y.corridors[c].half_width);
    }
  }
}

TEST(ProblemBuilder, GivesTheFileReadersProblemForTheSameKeyframes) {
  const auto read = read_problem_text(R"({"format": "snapplan.problem/1",
    "basis": {"coefficients": 12, "minimize_derivative": 4},
    "vehicles": [{"id": "quad", "keyframes": [
        {"t": 0.0, "position": [0, 0, 1], "velocity": [0.5, null, 0]},
        {"t": 1.5, "position": [1, 2, 1], "velocity": [null, 0.0, null], "t_fixed": true},
        {"t": 3.0, "position": [2, 0, 1], "yaw": 1.0, "yaw_rate": null}],
      "corridors": [{"segment": 1, "half_width": 0.2}]}]})");
  ASSERT_TRUE(read.problem) << to_string(read.errors.front());

  ProblemBuilder builder(Basis{.coefficients = 12, .minimize_derivative = 4});
  builder.vehicle("quad")
      .keyframe(0.0, {0, 0, 1})
      .velocity({0.5, kFree, 0.0})
      .keyframe(1.5, {1, 2, 1})
      .velocity({kFree, 0.0, kFree})
      .pinned()
      .keyframe(3.0, {2, 0, 1})
      .corridor(0.2)
      .yaw(1.0)
      .yaw_rate(kFree);
  const Problem built = builder.build();
  expect_same_vehicles(built, *read.problem);
  // The defaults themselves: rest at the ends (acceleration and jerk 0), free in the middle.
  EXPECT_EQ(built.vehicles[0].keyframes[0].fixed[0][2], 0.0);
  EXPECT_EQ(built.vehicles[0].keyframes[2].fixed[1][3], 0.0);
  EXPECT_FALSE(built.vehicles[0].keyframes[1].fixed[0][2].has_value());
  EXPECT_FALSE(built.vehicles[0].keyframes[2].fixed[3][1].has_value());  // yaw rate freed
  EXPECT_EQ(built.vehicles[0].keyframes[0].fixed[3][0], 0.0);            // yaw 0 at the start
}

TEST(ProblemBuilder, NamesEveryErrorWithItsPath) {
  ProblemBuilder builder;
  builder.vehicle("a", "nonesuch").keyframe(0.0, {0, 0, 0}).keyframe(-1.0, {1, 0, 0});
  try {
    builder.build();
    FAIL() << "an invalid problem was built";
  } catch (const InvalidProblem& e) {
    std::vector<std::string> paths;
    for (const ValidationError& error : e.errors()) paths.push_back(error.path);
    EXPECT_NE(std::find(paths.begin(), paths.end(), "vehicles[0].model"), paths.end());
    EXPECT_NE(std::find(paths.begin(), paths.end(), "vehicles[0].keyframes[1].t"), paths.end());
    EXPECT_NE(std::string(e.what()).find("vehicles[0].keyframes[1].t"), std::string::npos);
  }
}

TEST(ProblemBuilder, RefusesCallsOutOfOrder) {
  ProblemBuilder builder;
  VehicleBuilder& vehicle = builder.vehicle("a");
  EXPECT_THROW(vehicle.velocity({0, 0, 0}), std::logic_error);  // no keyframe yet
  vehicle.keyframe(0.0, {0, 0, 0});
  EXPECT_THROW(vehicle.corridor(0.1), std::logic_error);  // no segment yet
  EXPECT_THROW(vehicle.derivative(5, {0, 0, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace snapplan::planner
