// Problem files: defaults, and every class of bad input rejected with its JSON path.
#include "snapplan/planner/io/problem_file.h"

#include "test_problems.h"

#include <gtest/gtest.h>

namespace snapplan::planner {
namespace {

using test_problems::kGood;
using test_problems::with_vehicles;

TEST(ProblemFile, ReadsTheIssueExampleWithDefaults) {
  const ProblemReadResult read = read_problem_text(kGood);
  ASSERT_TRUE(read.problem) << (read.errors.empty() ? "" : to_string(read.errors[0]));
  const auto& keyframes = read.problem->vehicles[0].keyframes;
  ASSERT_EQ(keyframes.size(), 3u);
  // Ends at rest: velocity, acceleration, jerk 0; snap free; yaw rate 0; yaw 0 if absent.
  for (int axis = 0; axis < 3; ++axis) {
    for (int order = 1; order <= 3; ++order) EXPECT_EQ(keyframes[0].fixed[axis][order], 0.0);
    EXPECT_FALSE(keyframes[0].fixed[axis][4]);
    EXPECT_EQ(keyframes[2].fixed[axis][1], 0.0);
  }
  EXPECT_EQ(keyframes[0].fixed[3][1], 0.0);
  EXPECT_FALSE(keyframes[0].fixed[3][2]);
  // Interior: only what was given; null is free.
  EXPECT_FALSE(keyframes[1].fixed[0][1]);
  EXPECT_EQ(keyframes[1].fixed[1][1], 0.0);
  EXPECT_FALSE(keyframes[1].fixed[3][0]);  // yaw absent in the middle: free
  EXPECT_EQ(keyframes[2].fixed[3][0], 1.0);
}

TEST(ProblemFile, ExplicitNullFreesAnEndDerivative) {
  const auto read =
      read_problem_text(R"({"format": "snapplan.problem/1", "vehicles": [{"id": "a", "keyframes": [
    {"t": 0, "position": [0,0,0], "velocity": [null, 1, null]}, {"t": 1, "position": [1,1,1]}]}]})");
  ASSERT_TRUE(read.problem);
  const auto& first = read.problem->vehicles[0].keyframes[0];
  EXPECT_FALSE(first.fixed[0][1]);
  EXPECT_EQ(first.fixed[1][1], 1.0);
  EXPECT_EQ(first.fixed[0][2], 0.0);  // acceleration still at rest by default
}

// Each case: a problem text and the path the first error must name.
struct BadCase {
  const char* name;
  std::string text;
  std::string path;
  std::string reason_part;
  friend void PrintTo(const BadCase& c, std::ostream* out) { *out << c.name; }
};

const std::string kTwoKeyframes = R"([{"t": 0, "position": [0,0,1]}, {"t": 2, "position": [1,0,1]}])";
const std::string kOneVehicle = R"([{"id": "a", "keyframes": )" + kTwoKeyframes + "}]";

class BadProblem : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadProblem, IsRejectedWithPathAndReason) {
  const BadCase& c = GetParam();
  const ProblemReadResult read = read_problem_text(c.text);
  EXPECT_FALSE(read.problem);
  ASSERT_FALSE(read.errors.empty());
  bool found = false;
  for (const auto& error : read.errors)
    found = found || (error.path == c.path && error.reason.find(c.reason_part) != std::string::npos);
  std::string all;
  for (const auto& error : read.errors) all += to_string(error) + "\n";
  EXPECT_TRUE(found) << "wanted " << c.path << " / " << c.reason_part << ", got:\n" << all;
}

INSTANTIATE_TEST_SUITE_P(
    Classes, BadProblem,
    ::testing::Values(
        BadCase{"not_json", "{\"format\": ", "", "not valid JSON"},
        BadCase{"nan_literal", with_vehicles("[]").replace(1, 0, "\"x\": NaN, "), "", "not valid JSON"},
        BadCase{
            "overflowing_number",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 1e400, "position": [0,0,1]}, {"t": 2, "position": [1,0,1]}]}])"),
            "", "overflow"},
        BadCase{
            "huge_time",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 0, "position": [0,0,1]}, {"t": 1e300, "position": [1,0,1]}]}])"),
            "vehicles[0].keyframes[1].t", "within"},
        BadCase{
            "huge_value",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 0, "position": [1e200,0,1]}, {"t": 1, "position": [1,0,1]}]}])"),
            "vehicles[0].keyframes[0]", "exceeds"},
        BadCase{"unknown_format", R"({"format": "snapplan.problem/9", "vehicles": []})", "format",
                "unknown format"},
        BadCase{"missing_format", R"({"vehicles": []})", "format", "missing"},
        BadCase{"empty_vehicles", with_vehicles("[]"), "vehicles", "at least one vehicle"},
        BadCase{"missing_keyframes", with_vehicles(R"([{"id": "a"}])"), "vehicles[0].keyframes", "missing"},
        BadCase{
            "wrong_type_time",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": "zero", "position": [0,0,1]}, {"t": 2, "position": [1,0,1]}]}])"),
            "vehicles[0].keyframes[0].t", "must be a number"},
        BadCase{
            "wrong_length_velocity",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 0, "position": [0,0,1], "velocity": [0, 0]}, {"t": 2, "position": [1,0,1]}]}])"),
            "vehicles[0].keyframes[0].velocity", "3 entries"},
        BadCase{
            "unknown_field",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 0, "position": [0,0,1], "velocty": [0,0,0]}, {"t": 2, "position": [1,0,1]}]}])"),
            "vehicles[0].keyframes[0].velocty", "unknown field"},
        BadCase{
            "duplicate_derivative",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 0, "position": [0,0,1], "velocity": [0,0,0], "velocity": [1,0,0]}, {"t": 2, "position": [1,0,1]}]}])"),
            "vehicles[0].keyframes[0].velocity", "duplicate key"},
        BadCase{"one_keyframe",
                with_vehicles(R"([{"id": "a", "keyframes": [{"t": 0, "position": [0,0,1]}]}])"),
                "vehicles[0].keyframes", "at least two keyframes"},
        BadCase{
            "decreasing_times",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 2, "position": [0,0,1]}, {"t": 1, "position": [1,0,1]}]}])"),
            "vehicles[0].keyframes[1].t", "increase strictly"},
        BadCase{
            "short_segment",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 0, "position": [0,0,1]}, {"t": 1e-7, "position": [1,0,1]}]}])"),
            "vehicles[0].keyframes[1].t", "less than the minimum"},
        BadCase{
            "too_few_coefficients_for_constraints",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 0, "position": [0,0,1], "snap": [0,0,0]}, {"t": 2, "position": [1,0,1], "snap": [0,0,0]}]}])",
                R"("basis": {"coefficients": 9}, )"),
            "vehicles[0].keyframes[1]", "must be at least 10"},
        BadCase{"too_few_coefficients", with_vehicles(kOneVehicle, R"("basis": {"coefficients": 7}, )"),
                "basis.coefficients", "from 8"},
        BadCase{"too_many_coefficients", with_vehicles(kOneVehicle, R"("basis": {"coefficients": 16}, )"),
                "basis.coefficients", "to 15"},
        BadCase{"k_out_of_range", with_vehicles(kOneVehicle, R"("basis": {"minimize_derivative": 7}, )"),
                "basis.minimize_derivative", "from 2 to 5"},
        BadCase{"k_not_integer", with_vehicles(kOneVehicle, R"("basis": {"minimize_derivative": 3.5}, )"),
                "basis.minimize_derivative", "integer"},
        BadCase{"unknown_model",
                with_vehicles(R"([{"id": "a", "model": "x500", "keyframes": )" + kTwoKeyframes + "}]"),
                "vehicles[0].model", "unknown vehicle model"},
        BadCase{"duplicate_ids",
                with_vehicles(R"([{"id": "a", "keyframes": )" + kTwoKeyframes +
                              R"(}, {"id": "a", "keyframes": )" + kTwoKeyframes + "}]"),
                "vehicles[1].id", "duplicate vehicle id"},
        BadCase{
            "underdetermined_axis",
            with_vehicles(
                R"([{"id": "a", "keyframes": [{"t": 0, "position": [0,0,1], "velocity": [null,null,null], "acceleration": [null,null,null], "jerk": [null,null,null]}, {"t": 2, "position": [1,0,1], "velocity": [null,null,null], "acceleration": [null,null,null], "jerk": [null,null,null]}]}])"),
            "vehicles[0].keyframes", "underdetermined"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace snapplan::planner
